// Internal: SUNDIALS' serial N_Vector operations, compiled with flexdyn's flags. Debian's
// SUNDIALS 6.4 packages are built without optimisation (-O0: every loop index lives on the
// stack), and on the compliant arms the integrators' own vector arithmetic (histories, stage
// combinations, norms) cost more than the dynamics (docs/benchmarks.md). The operations here
// replace those of one serial vector; the integrators' other vectors are clones and inherit them.
// Not installed.
#pragma once
#include <nvector/nvector_serial.h>

namespace flexdyn {
namespace detail {

/// Installs flexdyn's kernels in v's operation table (a serial vector; clones inherit them).
void use_optimised_serial_ops(N_Vector v);

}  // namespace detail
}  // namespace flexdyn
