#!/usr/bin/env python3
"""The bad-input figures of docs/usage.md#bad-input, rerun.

Runs pzt on many user errors: malformed and out-of-range numbers on every kind of option,
contradicting options, bad files behind every file option, outputs that must not be replaced.
Every case must end with exit code 2, a message that names what is wrong
(the option by its flag, or the file), within the time limit, and leave no new file behind.

    scripts/bad_inputs.py [--pzt build/pzt] [--list]

Prints the counts and every case that fails; exit 0 when none does, 1 otherwise.
"""

import argparse
import os
import shutil
import stat
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LOG = os.path.join(ROOT, "datasets", "generated", "triangle.csv")
FIT = os.path.join(ROOT, "datasets", "piezo-pi-p885", "fit.json")
TIMEOUT_S = 20

# Cheap settings per command, so that a case pzt wrongly accepted ends quickly.
CHEAP = {
    "simulate": ["--t-end", "0.001", "--sample-interval", "1e-4"],
    "tune": ["--tuner", "pso", "--index", "IAE", "--budget", "2", "--t-end", "0.005", "--quiet",
             "--out", "never.json"],
    "identify": [LOG, "--max-iterations", "1", "--screening-starts", "0"],
    "export": ["--format", "json"],
    "bench": ["--tuners", "pso", "--indices", "iae", "--seeds", "1", "--budget", "2",
              "--t-end", "0.005", "--quiet", "--no-plots", "--out", "bench_out"],
    "pipeline": [LOG, "--multistart", "0", "--budget", "2", "--out", "never_dir"],
}

FLOAT_OPTIONS = [
    ("simulate", "--t-end"), ("simulate", "--sample-interval"), ("simulate", "--kp"),
    ("simulate", "--tolerance"), ("simulate", "--itse-weight"), ("tune", "--t-end"),
    ("tune", "--ts"), ("tune", "--time-limit"), ("identify", "--rate"),
    ("identify", "--loss-scale"), ("export", "--ts"), ("bench", "--t-end"),
    ("pipeline", "--ts"),
]
INT_OPTIONS = [
    ("tune", "--budget"), ("tune", "--seed"), ("tune", "--threads"),
    ("identify", "--max-iterations"), ("identify", "--multistart"), ("identify", "--seed"),
    ("identify", "--threads"), ("identify", "--skip-samples"), ("identify", "--screening-starts"),
    ("bench", "--seeds"), ("bench", "--budget"), ("bench", "--jobs"), ("bench", "--seed"),
    ("pipeline", "--budget"), ("pipeline", "--seed"), ("pipeline", "--multistart"),
]
BAD_FLOATS = ["0x10", "0X1p4", "nan", "NaN", "inf", "-inf", "infinity", "1e400", "-1e400", "",
              " 1", "1 ", "0.3x", "1,5", "--", "-0", "-0.0", "1e", ".", "+-1", "1..2",
              "\u0661", "1\x1b[31m"]
BAD_INTS = ["-1", "1e20", "1e3", "0x10", "", "1.5", "99999999999999999999",
            "-99999999999999999999", " 1", "1 ", "+", "1_000", "2x", "nan", "inf", "--"]
# Values a whole-number option may take but not these options: each must be >= 1.
NON_POSITIVE_FOR = {"--budget": ["0"], "--seeds": ["0"], "--threads": ["0"], "--jobs": []}


def cases(scratch):
    """(name, argv, locator, may_create): locator must appear in the message."""
    out = []
    for command, flag in FLOAT_OPTIONS:
        for value in BAD_FLOATS:
            out.append((f"{command} {flag} {value!r}", [command] + cheap(command, flag) +
                        [flag + "=" + value], flag))
    for command, flag in INT_OPTIONS:
        for value in BAD_INTS + NON_POSITIVE_FOR.get(flag, []):
            out.append((f"{command} {flag} {value!r}", [command] + cheap(command, flag) +
                        [flag + "=" + value], flag))
    # Contradictions.
    for a, b in [("--time-col", "--input-col"), ("--time-col", "--output-col"),
                 ("--input-col", "--output-col")]:
        for value in ["2", "voltage_V"]:
            for command in ["identify", "pipeline"]:
                out.append((f"{command} {a} {b} {value}", [command] + cheap(command) +
                            [a, value, b, value], a))
    out += [
        ("tune --ts -1 without a target", ["tune"] + cheap("tune", "--ts") + ["--ts=-1"], "--ts"),
        ("identify --skip-samples = length", ["identify"] + cheap("identify") +
         ["--skip-samples", "3001"], "--skip-samples"),
        ("identify --skip-samples beyond", ["identify"] + cheap("identify") +
         ["--skip-samples", "100000"], "--skip-samples"),
        ("simulate --sample-interval -0", ["simulate", "--sample-interval=-0"],
         "--sample-interval"),
        ("identify one column by index and by name", ["identify"] + cheap("identify") +
         ["--input-col", "2", "--output-col", "voltage_V"], "--input-col"),
        ("identify time column by name, input by index", ["identify"] + cheap("identify") +
         ["--time-col", "t_s", "--input-col", "1"], "--time-col"),
        ("sampled: t_ms header, time not increasing", ["simulate"] + CHEAP["simulate"] +
         ["--signal", "sampled:file=" + write(scratch, "t_ms.csv", "t_ms,u_V\n0,0\n2,1\n1,2\n")],
         "t_ms.csv"),
    ]
    # Bad files behind every file option.
    files = bad_files(scratch)
    file_options = [
        ("simulate --plant", ["simulate"] + CHEAP["simulate"] + ["--plant"], "json"),
        ("simulate --gains", ["simulate"] + CHEAP["simulate"] + ["--gains"], "json"),
        ("simulate --model", ["simulate"] + CHEAP["simulate"] + ["--model"], "json"),
        ("simulate sampled:file=", ["simulate"] + CHEAP["simulate"] + ["--signal"], "csv"),
        ("identify LOG", ["identify", "--max-iterations", "1"], "csv"),
        ("identify --validate", ["identify"] + CHEAP["identify"] + ["--validate"], "csv"),
        ("identify --spec", ["identify"] + CHEAP["identify"] + ["--spec"], "json"),
        ("tune --plant", ["tune"] + CHEAP["tune"] + ["--plant"], "json"),
        ("tune --gains", ["tune"] + CHEAP["tune"] + ["--gains"], "json"),
        ("export --gains", ["export", "--format", "json", "--out",
                            os.path.join(scratch, "never.json"), "--gains"], "json"),
        ("export --check", ["export", "--check"], "any"),
        ("bench --suite", ["bench", "--quiet", "--no-plots", "--out",
                           os.path.join(scratch, "never"), "--suite"], "json"),
        ("pipeline LOG", ["pipeline", "--out", os.path.join(scratch, "never"),
                          "--budget", "2"], "csv"),
    ]
    for name, argv, kind in file_options:
        for label, path in files:
            if kind == "json" and label.startswith("csv:") or kind == "csv" and label.startswith(
                    "json:"):
                continue
            value = "sampled:file=" + path if name.endswith("sampled:file=") else path
            out.append((f"{name} {label}", argv + [value], os.path.basename(path)))
    # Outputs that must not be replaced or written through.
    existing = write(scratch, "existing.txt", "keep")
    gains = write(scratch, "gains.json", '{"Kp": 62.61, "Ki": 80.0102, "Kd": 0.0}')
    log_copy = os.path.join(scratch, "log.csv")
    shutil.copy(LOG, log_copy)
    fit_copy = os.path.join(scratch, "fit.json")
    shutil.copy(FIT, fit_copy)
    fifo = os.path.join(scratch, "fifo")
    os.mkfifo(fifo)
    directory = os.path.join(scratch, "a_directory")
    os.mkdir(directory)
    os.symlink(fit_copy, os.path.join(scratch, "fit_link.json"))
    for command, flag in [("simulate", "--out"), ("simulate", "--json"), ("identify", "--out"),
                          ("tune", "--out"), ("export", "--out"), ("reproduce", "--json")]:
        base = [command] + cheap(command, flag)
        if command == "export":
            base += ["--gains", gains]
        out.append((f"{command} {flag} existing", base + [flag, existing], flag))
        out.append((f"{command} {flag} a directory", base + ["--force", flag, directory],
                    "a_directory"))
        out.append((f"{command} {flag} FIFO without reader", base + ["--force", flag, fifo],
                    "fifo"))
    out += [
        ("identify log --out log", ["identify", log_copy, "--force", "--out", log_copy], "--out"),
        ("tune --plant fit --out fit", ["tune"] + cheap("tune", "--out") +
         ["--plant", fit_copy, "--force", "--out", fit_copy], "--plant"),
        ("tune --plant fit --out link-to-fit", ["tune"] + cheap("tune", "--out") +
         ["--plant", fit_copy, "--force", "--out", os.path.join(scratch, "fit_link.json")],
         "--plant"),
        ("simulate --out a --json a", ["simulate"] + CHEAP["simulate"] +
         ["--out", os.path.join(scratch, "same"), "--json", os.path.join(scratch, "same")],
         "--json"),
        ("simulate --out in a missing directory", ["simulate"] + CHEAP["simulate"] +
         ["--out", os.path.join(scratch, "no", "such", "dir", "t.csv")], "t.csv"),
    ]
    return out


def cheap(command, without=None):
    """The command's cheap settings, minus the option under test and its value."""
    args, out, skip = CHEAP.get(command, []), [], False
    for i, a in enumerate(args):
        if skip:
            skip = False
            continue
        if a == without:
            skip = i + 1 < len(args) and not args[i + 1].startswith("--")
            continue
        out.append(a)
    return out


def write(scratch, name, text, binary=False):
    path = os.path.join(scratch, name)
    with open(path, "wb" if binary else "w") as f:
        f.write(text)
    return path


def bad_files(scratch):
    d = os.path.join(scratch, "inputs")
    os.mkdir(d)
    csv_header = "t_s,voltage_V,displacement_m\n"
    os.mkdir(os.path.join(d, "dir.file"))
    return [
        ("missing", os.path.join(d, "missing.file")),
        ("a directory", os.path.join(d, "dir.file")),
        ("empty", write(d, "empty.file", "")),
        ("utf-16", write(d, "utf16.file", "\ufeff{}".encode("utf-16-le"), binary=True)),
        ("NUL bytes", write(d, "nul.file", b"\x00\x01\x02binary", binary=True)),
        ("json: truncated", write(d, "truncated.json", '{"m": 2,\n "k": ')),
        ("json: wrong type", write(d, "wrong_type.json", '{"m": "two", "Kp": [1]}')),
        ("json: 1e400", write(d, "huge.json", '{"m": 1e400, "Kp": 1e400, "Ki": 1, "Kd": 0}')),
        ("json: an array", write(d, "array.json", "[1, 2, 3]")),
        ("csv: junk cell", write(d, "junk.csv", csv_header + "0,1,2\n1e-4,0.3x,2\n")),
        ("csv: ragged", write(d, "ragged.csv", csv_header + "0,1,2\n1e-4,1\n")),
        ("csv: 1e400", write(d, "huge.csv", csv_header + "0,1,2\n1e-4,1e400,2\n")),
        ("csv: time backwards", write(d, "backwards.csv", csv_header +
                                      "".join(f"{t},1,2\n" for t in [0, 2e-4, 1e-4, 3e-4]))),
        ("csv: header only", write(d, "header.csv", csv_header)),
    ]


def snapshot(scratch):
    found = set()
    for dirpath, dirnames, filenames in os.walk(scratch):
        for n in dirnames + filenames:
            found.add(os.path.join(dirpath, n))
    return found


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--pzt", default=os.path.join(ROOT, "build", "pzt"))
    parser.add_argument("--list", action="store_true", help="print every case")
    args = parser.parse_args()
    scratch = tempfile.mkdtemp(prefix="pzt_bad_inputs_")
    os.chdir(scratch)
    try:
        all_cases = cases(scratch)
        counts = {"located": 0, "unlocated": 0, "other exit": 0, "timeout": 0, "left files": 0}
        failures = []
        for name, argv, locator in all_cases:
            before = snapshot(scratch)
            try:
                r = subprocess.run([args.pzt] + argv, capture_output=True, text=True,
                                   errors="replace", timeout=TIMEOUT_S, stdin=subprocess.DEVNULL)
                code, err = r.returncode, r.stderr
            except subprocess.TimeoutExpired:
                code, err = None, ""
            left = sorted(snapshot(scratch) - before)
            for p in left:
                if os.path.isdir(p) and not os.path.islink(p):
                    shutil.rmtree(p, ignore_errors=True)
                elif os.path.lexists(p):
                    os.remove(p)
            if code is None:
                verdict = "timeout"
            elif code != 2:
                verdict = "other exit"
            elif locator not in err:
                verdict = "unlocated"
            else:
                verdict = "located"
            if left and verdict == "located":
                verdict = "left files"
            counts[verdict] += 1
            line = err.strip().splitlines()[-1] if err.strip() else ""
            if verdict != "located":
                failures.append(f"  {verdict}: {name} (exit {code}): {line[:160]}"
                                + (f" [left {', '.join(os.path.basename(p) for p in left)}]"
                                   if left else ""))
            elif args.list:
                print(f"  ok: {name}: {line[:160]}")
        print(f"bad_inputs: {len(all_cases)} cases: {counts['located']} exit 2 with a located "
              f"message, {counts['unlocated']} exit 2 without the option or file named, "
              f"{counts['other exit']} another exit code, {counts['timeout']} over "
              f"{TIMEOUT_S} s, {counts['left files']} left files behind")
        for f in failures:
            print(f)
        return 0 if not failures else 1
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
