"""Running Debian's xfoil 6.99 from a script (used by make_naca0012_polar.py and
make_naca0012_cp.py).

Debian's xfoil is built with gfortran floating-point traps enabled (-ffpe-trap) and aborts with
SIGFPE in its first panel solve. fpe_shim() builds a two-line shared library that replaces
_gfortran_set_fpe with a no-op; running xfoil with it in LD_PRELOAD gives the IEEE defaults of
upstream builds. Standard library only.
"""
import os
import shutil
import subprocess


class ShimError(RuntimeError):
    pass


def fpe_shim(tmp):
    """Builds the shim in the folder tmp and returns the library's path."""
    src = os.path.join(tmp, "nofpe.c")
    lib = os.path.join(tmp, "nofpe.so")
    with open(src, "w") as f:
        f.write("void _gfortran_set_fpe(int v) { (void)v; }\n")
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        raise ShimError("a C compiler (cc) is needed to build the FPE shim for Debian's xfoil")
    subprocess.run([cc, "-shared", "-fPIC", "-o", lib, src], check=True)
    return lib
