"""scripts/fit_log_polynomial.py prints the coefficients pic/normal.h's log uses."""
import re
import subprocess

import numpy as np

from conftest import ROOT

SCRIPT = ROOT / "scripts" / "fit_log_polynomial.py"


def hex_floats(text):
    return [float.fromhex(m.rstrip("f")) for m in re.findall(r"-?0x[0-9a-f.]+p[-+]?\d+f", text)]


def test_the_fit_gives_the_coefficients_in_the_source():
    done = subprocess.run(["/usr/bin/python3", str(SCRIPT)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    fitted = hex_floats(done.stdout.splitlines()[-1])
    source = (ROOT / "pic" / "normal.h").read_text()
    table = re.search(r"constexpr float kP\[8\] = \{([^}]*)\}", source)
    assert table, "pic/normal.h: no kP[8] table in log_positive"
    source_coefficients = hex_floats(table.group(1))
    assert len(fitted) == len(source_coefficients) == 8
    # Bitwise here; another LAPACK may round a refitted coefficient the other way, so one float
    # ulp is allowed.
    for fit, used in zip(np.float32(fitted), np.float32(source_coefficients)):
        assert abs(int(fit.view(np.int32)) - int(used.view(np.int32))) <= 1, (fit, used)


def test_an_unknown_argument_is_refused_with_exit_2():
    done = subprocess.run(["/usr/bin/python3", str(SCRIPT), "--degree", "9"], capture_output=True, text=True)
    assert done.returncode == 2
    assert "unrecognized arguments: --degree 9" in done.stderr
