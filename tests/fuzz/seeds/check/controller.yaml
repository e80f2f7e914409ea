# pzt export: yaml (the json format's content)

d_m_per_V: 9.013e-07
discrete_pid:
  d_a1: 0.5
  d_b0: 5.0
  d_b1: -5.0
  i_c0: 0.00400051
  i_c1: 0.00400051
  kp: 62.61
  law: "u_k = kp e_k + I_k + D_k; I_k = I_k-1 + i_c0 e_k + i_c1 e_k-1; D_k = d_a1 D_k-1 + d_b0 s_k + d_b1 s_k-1; e in V"
discretization:
  DFormula: "BackwardEuler"
  IFormula: "Trapezoidal"
  Tf_s: 0.0001
  derivative_on: "error"
error_unit: "um"
feedforward:
  law: "u = u_ref + hhat / d + PID"
  mode: "hybrid"
  u_ref_per_setpoint: 1.1095084877399313
  u_ref_per_setpoint_unit: "V/um"
format: "pzt-controller"
gains_on_error_in_V:
  Kd: 0.001
  Ki: 80.0102
  Kp: 62.61
  units:
    Kd: "V s/V"
    Ki: "V/(V s)"
    Kp: "V/V"
gains_on_error_in_unit:
  Kd: 0.0011095084877399313
  Ki: 88.77199600576944
  Kp: 69.4663264173971
  units:
    Kd: "V s/um"
    Ki: "V/(um s)"
    Kp: "V/um"
limits:
  anti_windup: "clamping"
  u_max_V: ~
  u_min_V: ~
model: "piezo-stage"
observer:
  L: [-1984.8202764976959, 3867123.7511945465, -0.009548]
  drive: "reference"
  gamma_u_per_V: [6.223334902253379e-10, 1.1204604016062168e-05, 1.9812248610996467e-16]
  gamma_y_per_m: [-0.19884344874688356, 387.4452618629856, -1.0496703894725029e-06]
  hysteresis:
    alpha_d_m_per_V: 3.42494e-07
    beta_per_V: 0.0335
    gamma_per_V: 0.0295
  phi: [[1.1981529644573023, 9.983512111332467e-05, -0.0006904842896086021], [-399.8768651205793, 0.7985488600852694, -12.431603257586193], [1.0494505708925715e-06, 4.7687514912967e-11, 0.9999999997801796]]
  poles_rad_per_s: [-10.0, -11.0, -12.0]
  state: "[xhat_m, vhat_m_per_s, hhat_m]"
plant:
  alpha: 0.38
  b: 4378.67
  beta: 0.0335
  d: 9.013e-07
  gamma: 0.0295
  k: 300000.0
  m: 2.17
  n: 1.0
sample_time_s: 0.0001
source: "/tmp/hq/g.json"
tuning:
  {}
version: 1
