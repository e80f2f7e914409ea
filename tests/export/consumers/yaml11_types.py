"""The exported YAML files read by PyYAML (a YAML 1.1 loader, as many tools are).

usage: yaml11_types.py EXPORT.yaml EXPORT.json   every scalar keeps the json export's type
       yaml11_types.py ROS2.yaml                 every pid_controller gain is a float
Exits 1 naming the first field whose type differs.
"""
import json
import sys

import yaml


def same_types(y, j, where):
    if isinstance(j, dict):
        assert isinstance(y, dict), where
        for k in j:
            same_types(y[k], j[k], where + "." + k)
    elif isinstance(j, list):
        assert isinstance(y, list) and len(y) == len(j), where
        for i, (a, b) in enumerate(zip(y, j)):
            same_types(a, b, "%s[%d]" % (where, i))
    elif isinstance(j, bool) or j is None or isinstance(j, str):
        assert y == j, "%s: %r != %r" % (where, y, j)
    elif isinstance(j, float):
        assert isinstance(y, float), "%s = %r reads as %s, not float" % (where, y, type(y).__name__)
        assert y == j, "%s: %r != %r" % (where, y, j)
    else:
        assert isinstance(y, int) and not isinstance(y, bool), where


def main():
    try:
        doc = yaml.safe_load(open(sys.argv[1]))
        if len(sys.argv) > 2:
            same_types(doc, json.load(open(sys.argv[2])), "")
        else:
            params = doc["pid_controller"]["ros__parameters"]
            gains = params["gains"][params["dof_names"][0]]
            for key in ("p", "i", "d", "i_clamp_min", "i_clamp_max", "feedforward_gain",
                        "u_clamp_min", "u_clamp_max", "tracking_time_constant", "error_deadband"):
                if key in gains:
                    assert isinstance(gains[key], float), "gains.%s = %r reads as %s" % (
                        key, gains[key], type(gains[key]).__name__)
    except AssertionError as e:
        print("type mismatch: %s" % e, file=sys.stderr)
        sys.exit(1)


main()
