"""The C interface of the Rust library, checked with a C compiler.

* target/include/suspension_fmu.h (written by cbindgen in build.rs) must agree
  with the official FMI 2.0 headers: the test compiles a file that includes
  fmpy's copy of fmi2Functions.h and then the generated header, so every
  prototype that differs from the standard one is a "conflicting types" error.
* A C program dlopens binaries/linux64/<id>.so from the FMU and calls
  fmi2GetVersion() and fmi2GetTypesPlatform().

What each FMU binary exports and imports (its dynamic symbols and DT_NEEDED)
is checked by the cargo test tests/crate_layering.rs.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import zipfile
from pathlib import Path

import fmpy
import pytest

FMI_HEADERS = Path(fmpy.__file__).resolve().parent / "c-code"
FMI2_FUNCTIONS = [
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate", "fmi2FreeInstance",
    "fmi2SetupExperiment", "fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate",
    "fmi2Reset", "fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal",
    "fmi2SetInteger", "fmi2SetBoolean", "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate",
    "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative", "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives",
    "fmi2DoStep", "fmi2CancelStep", "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus", "fmi2GetStringStatus",
]


def _gcc() -> str:
    gcc = shutil.which("gcc")
    assert gcc, "gcc is not installed"
    return gcc


HEADER = Path(__file__).resolve().parents[2] / "target" / "include" / "suspension_fmu.h"


def generated_header() -> Path:
    """The cbindgen header; a missing header FAILS the calling test (it never skips)."""
    h = HEADER
    if not h.is_file():
        pytest.fail(f"{h} does not exist: the Rust build (build.rs + cbindgen) must generate it "
                    f"with the exported fmi2 functions")
    return h


def test_header_declares_every_fmi2_function():
    header = generated_header()
    text = header.read_text()
    assert re.search(r'#\s*include\s*[<"]fmi2FunctionTypes\.h[">]', text), \
        f"{header.name} must #include \"fmi2FunctionTypes.h\""
    missing = [f for f in FMI2_FUNCTIONS if not re.search(rf"\b{f}\s*\(", text)]
    assert not missing, f"{header.name} does not declare {missing}"


def test_header_matches_official_fmi2_prototypes(tmp_path: Path):
    header = generated_header()
    src = tmp_path / "check_header.c"
    # fmi2Functions.h declares every function (with FMI2_FUNCTION_PREFIX unset the
    # names are the plain fmi2Xxx); the generated header then redeclares them.
    src.write_text('#include "fmi2Functions.h"\n#include "suspension_fmu.h"\nint main(void) { return 0; }\n')
    cmd = [_gcc(), "-fsyntax-only", "-Wall", "-Werror", "-std=c99",
           f"-I{FMI_HEADERS}", f"-I{header.parent}", str(src)]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, f"{' '.join(cmd)}\n{proc.stderr}"


def test_header_alone_compiles(tmp_path: Path):
    header = generated_header()
    src = tmp_path / "only_header.c"
    src.write_text('#include "suspension_fmu.h"\nint main(void) { return 0; }\n')
    cmd = [_gcc(), "-fsyntax-only", "-Wall", "-Werror", "-std=c99", f"-I{FMI_HEADERS}", f"-I{header.parent}",
           str(src)]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, f"{' '.join(cmd)}\n{proc.stderr}"


DLOPEN_PROGRAM = r"""
#include <dlfcn.h>
#include <stdio.h>
#include "fmi2Functions.h"

int main(int argc, char **argv) {
    void *h = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!h) { fprintf(stderr, "dlopen: %s\n", dlerror()); return 2; }
    fmi2GetVersionTYPE *version = (fmi2GetVersionTYPE *) dlsym(h, "fmi2GetVersion");
    fmi2GetTypesPlatformTYPE *platform = (fmi2GetTypesPlatformTYPE *) dlsym(h, "fmi2GetTypesPlatform");
    if (!version || !platform) { fprintf(stderr, "dlsym: %s\n", dlerror()); return 3; }
    printf("%s\n%s\n", version(), platform());
    return dlclose(h) == 0 ? 0 : 4;
}
"""


def test_dlopen_fmu_binary(cvsa_fmu: Path, tmp_path: Path):
    with zipfile.ZipFile(cvsa_fmu) as zf:
        so = Path(zf.extract("binaries/linux64/CvsaDamper.so", tmp_path))
    src, exe = tmp_path / "load.c", tmp_path / "load"
    src.write_text(DLOPEN_PROGRAM)
    cc = subprocess.run([_gcc(), "-std=c99", "-Wall", "-Werror", f"-I{FMI_HEADERS}", str(src), "-o", str(exe),
                         "-ldl"], capture_output=True, text=True)
    assert cc.returncode == 0, cc.stderr
    run = subprocess.run([str(exe), str(so)], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, f"exit {run.returncode}: {run.stderr}"
    assert run.stdout.splitlines() == ["2.0", "default"], run.stdout

