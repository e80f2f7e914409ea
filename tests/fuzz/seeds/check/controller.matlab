% pzt export: matlab d_m_per_V=9.013e-07 error_unit=um Ts_s=0.0001
% Discrete hybrid controller from /tmp/hq/g.json. Error in um, output in V.
% Runs unmodified in MATLAB (Control System Toolbox) and GNU Octave (control package).
if exist('OCTAVE_VERSION', 'builtin'), pkg load control; end
d = 9.013e-07;  % m/V, the d used for the unit conversion
Ts = 0.0001;  % s
Kp = 69.4663264173971;  % V/um
Ki = 88.77199600576944;  % V/(um s)
Kd = 0.0011095084877399313;  % V s/um
Tf = 0.0001;  % s, derivative filter
% The discrete PID pzt runs (IFormula Trapezoidal, DFormula BackwardEuler), built as explicit
% transfer functions in z so that MATLAB and Octave give the same numbers (Octave's
% pid() knows no IFormula/DFormula and puts continuous coefficients into z):
%   u_pid = C_pi e + C_d s, s = e
% From zero states C equals pzt's controller whenever the error is zero at the first
% sample (a stage at rest); pzt starts its states at the first error instead (no kick).
kp_z = 69.4663264173971;
C_pi = kp_z + tf([0.0044385998002884714 0.0044385998002884714], [1 -1], Ts);  % V/um
C_d = tf([5.547542438699656 -5.547542438699656], [1 -0.5], Ts);  % V/um
C = C_pi + C_d;  % u_pid = C e
if ~exist('OCTAVE_VERSION', 'builtin')
  % The same controller as MATLAB's pid object (identical coefficients):
  C_pid = pid(Kp, Ki, Kd, Tf, Ts, 'IFormula', 'Trapezoidal', 'DFormula', 'BackwardEuler');
end
u_limits = [-1e308 1e308];  % V, the total command is clamped here
% Hysteresis observer, state [xhat (m); vhat (m/s); hhat (m)], input u_obs (V, the reference), output y (m)
A = [0 1 0; -138248.84792626728 -2017.8202764976959 -138248.84792626728; 0 0 0];
B = [0; 0.12460368663594469; 0];
C_obs = [1 0 0];
L = [-1984.8202764976959; 3867123.7511945465; -0.009548];
% Exact zero-order-hold discretisation of the linear part (hhat jumps with u_obs by the
% exact Bouc-Wen update at each sample):
Phi = [1.1981529644573023 9.983512111332467e-05 -0.0006904842896086021; -399.8768651205793 0.7985488600852694 -12.431603257586193; 1.0494505708925715e-06 4.7687514912967e-11 0.9999999997801796];
Gamma_u = [6.223334902253379e-10; 1.1204604016062168e-05; 1.9812248610996467e-16];
Gamma_y = [-0.19884344874688356; 387.4452618629856; -1.0496703894725029e-06];
bouc_wen = struct('alpha_d', 3.42494e-07, 'beta', 0.0335, 'gamma', 0.0295);  % m/V, 1/V, 1/V
% Feedforward: u = u_ref + hhat / d + u_pid, u_ref = r / d (r in m)
