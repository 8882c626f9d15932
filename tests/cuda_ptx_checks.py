"""Compile every kernel of a CUDA time step to PTX, with the argument types the stepper
launches it with, without a GPU (NVVM from the CUDA toolkit wheels is enough).

The simulator (tests/cuda_sim_checks.py) checks what the kernels compute; this checks that
the real CUDA target compiles them: the scalar physics turned into device functions, the
tuples, atomics and shared memory. A CudaStepper is driven through two steps (one with the
Shepard filter) with host arrays standing in for device arrays; each kernel launch is
compiled for compute capability ``CC`` instead of run. Prints JSON: kernel -> {lines, entry
(a ``.visible .entry`` kernel), params (the entry's parameters), arguments (the launch's),
returns (a ``ret;`` in its body)}.

    python tests/cuda_ptx_checks.py            # needs numba-cuda[cu12] (libnvvm), no GPU
"""
from __future__ import annotations

import json
import sys

import numpy as np
from numba import cuda, typeof

from sphillway.backends import cuda_kernels as K, cuda_stepper
from sphillway.solver.checks import InstabilityError

sys.path.insert(0, str(__import__("pathlib").Path(__file__).parent))
from cuda_sim_checks import SCHEMES, SINGLE, tiny_case, tiny_channel  # noqa: E402

CC = (9, 0)  # H100 / H200


class HostArray(np.ndarray):
    """A numpy array with the two device-array methods the stepper calls."""

    def copy_to_host(self):
        return np.array(self)

    def copy_to_device(self, a):
        self[...] = a


class HostCuda:
    """Stands in for numba.cuda: arrays stay on the host."""

    @staticmethod
    def to_device(a):
        return np.array(a).view(HostArray)

    @staticmethod
    def device_array(shape, dtype=np.float64):
        return np.zeros(shape, dtype).view(HostArray)


class CompileInsteadOfLaunch:
    """kernel[grid, block](*args) compiles the kernel for the arguments' types (and checks
    that every array argument is a device array)."""

    compiled: dict[str, dict] = {}

    def __init__(self, kernel, name):
        self.kernel, self.name = kernel, name

    def __getitem__(self, config):
        def launch(*args):
            for k, a in enumerate(args):  # a plain host array would be copied to and fro at every launch
                if isinstance(a, np.ndarray) and not isinstance(a, HostArray):
                    raise TypeError(f"{self.name}: argument {k} is a host array, not a device array")
            types = tuple(typeof(np.asarray(a)) if isinstance(a, np.ndarray) else typeof(a) for a in args)
            if self.name not in self.compiled:
                ptx, _ = cuda.compile_ptx(self.kernel.py_func, types, cc=CC)
                body = ptx.split(".entry", 1)[-1]
                self.compiled[self.name] = {"lines": ptx.count("\n"), "entry": ".visible .entry" in ptx,
                                            "params": body.split(")", 1)[0].count(".param"),
                                            "arguments": len(args),
                                            "returns": "ret;" in body}
        return launch


class FakeDevice:
    """What a device function's compilation asks of the current device (no driver here)."""

    compute_capability = CC


def compile_instead(stepper, label: str) -> None:
    """Every kernel of ``stepper``'s step compiled at its launch instead of run (the
    scheme-dependent stages named with ``label``)."""
    names = ("cell_keys", "scan_blocks", "scan_totals", "add_offsets", "place", "sort_cells", "gather")
    stepper._sort = tuple(CompileInsteadOfLaunch(k, n) for k, n in zip(stepper._sort, names))
    if stepper._shepard is not None:  # (a scheme with density diffusion runs no filter)
        stepper._shepard = CompileInsteadOfLaunch(stepper._shepard, "shepard")
    if stepper._mdbc is not None:  # (mDBC walls only)
        stepper._mdbc = CompileInsteadOfLaunch(stepper._mdbc, "mdbc")
    stepper._particle_terms = CompileInsteadOfLaunch(stepper._particle_terms, "particle_terms")
    stepper._predictor = CompileInsteadOfLaunch(stepper._predictor, f"predictor[{label}]")
    stepper._corrector = CompileInsteadOfLaunch(stepper._corrector, f"corrector[{label}]")
    if stepper._kept_predictor is not None:  # (pec: launched from the second step, the rates kept)
        stepper._kept_predictor = CompileInsteadOfLaunch(stepper._kept_predictor, "kept_predictor")
    stepper._clock = tuple(CompileInsteadOfLaunch(k, n) for k, n in zip(stepper._clock, ("clock_begin", "clock_end")))


def left_by_a_step(stepper, halt: float = K.RUNNING) -> None:
    """The status block as the launches of one step would leave it: that step done (or, with
    ``halt`` COLLAPSED, failed), the particles in it."""
    st = stepper._status
    st[:] = 0.0
    st[K.DT], st[K.BAD], st[K.DT_NEXT] = 1.0, 1e30, 1e-4
    st[K.COUNT], st[K.HALT], st[K.DONE] = stepper.n, halt, 0.0 if halt == K.COLLAPSED else 1.0


def main() -> int:
    import numba.cuda.compiler
    import numba.cuda.dispatcher
    numba.cuda.dispatcher.get_current_device = FakeDevice
    numba.cuda.compiler.get_current_device = FakeDevice
    cuda_stepper.require_cuda = lambda: HostCuda()
    cuda_stepper.device_name = lambda: f"PTX for compute capability {CC}"
    for label, scheme in (*SCHEMES.items(), ("float32", SINGLE)):  # float32: the pair arithmetic's variant
        case = tiny_case(scheme)
        stepper = cuda_stepper.CudaStepper(case.particles, case.scheme, case.eos, case.dx, case.boundaries)
        compile_instead(stepper, label)
        left_by_a_step(stepper)  # what the launches would leave: a good step
        stepper.step(2, 0.0, 1e-4, 1e-4, 0.0)  # step 2: the Shepard filter's step
        try:
            left_by_a_step(stepper, K.COLLAPSED)
            stepper.step(3, 1e-4, 1e-4, 2e-4, 1.0)
        except InstabilityError:  # dt "collapsed": the error path ran too
            pass
    names = ("rows", "convert", "probe", "level", "above", "speeds", "mark", "append", "set_buffer", "mls")
    for variant, keys in (("fluid", {}), ("power_mls", {"inlet_profile": "power", "inlet_density": "mls"})):
        case = tiny_channel(**keys)  # the inlet's kernels (issue 29), with each profile's and density's branches
        stepper = cuda_stepper.CudaStepper(case.particles, case.scheme, case.eos, case.dx, case.boundaries)
        compile_instead(stepper, f"inlet_{variant}")
        inlet = stepper._inlet
        inlet.kernels = tuple(CompileInsteadOfLaunch(k, f"inlet_{n}[{variant}]") for k, n in zip(inlet.kernels, names))
        left_by_a_step(stepper)
        stepper.step(1, 0.0, 1e-4, 1e-4, 0.0)
    stepper._fastest = (CompileInsteadOfLaunch(stepper._fastest[0], "block_fastest"),
                        CompileInsteadOfLaunch(stepper._fastest[1], "fastest"))
    stepper.fastest_fluid()  # the flow watch's figures reduced on the device
    copy = cuda_stepper.K.copy_columns_kernel()  # the blocks' growth (an inlet's count nearing the capacity)
    cuda_stepper.K.copy_columns_kernel = lambda: CompileInsteadOfLaunch(copy, "copy_columns")
    stepper._make_room(stepper._capacity, keep=stepper.n)  # more than the blocks hold: they double
    json.dump(CompileInsteadOfLaunch.compiled, sys.stdout)
    return 0


if __name__ == "__main__":
    sys.exit(main())
