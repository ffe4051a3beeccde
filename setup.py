"""The compiled kernels (``swarmpath._ckernel``); everything else is in pyproject.toml.

The extension is optional: where it does not compile (no C compiler), the install goes
on without it and swarmpath uses its numpy code (same formulas, slower). It is compiled
without fast-math and without FMA contraction, so its results are the same bit for bit
on every machine with the same C math library (docs/performance.md).
"""

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

# No fused multiply-add (GCC contracts a * b + c by default where the CPU has FMA) and no
# value-changing optimisations: the kernels must round exactly like the numpy code.
STRICT_FP = {
    "unix": ["-O2", "-ffp-contract=off", "-fno-fast-math"],
    "mingw32": ["-O2", "-ffp-contract=off", "-fno-fast-math"],
    "msvc": ["/O2", "/fp:precise"],
}


class StrictBuildExt(build_ext):
    def build_extensions(self):
        flags = STRICT_FP.get(self.compiler.compiler_type, [])
        for ext in self.extensions:
            ext.extra_compile_args = [*flags, *ext.extra_compile_args]
        super().build_extensions()


setup(
    ext_modules=[Extension("swarmpath._ckernel", ["src/swarmpath/_ckernel.c"], optional=True)],
    cmdclass={"build_ext": StrictBuildExt},
)
