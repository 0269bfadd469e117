// The serial N_Vector's element loops, compiled with this project's flags.
//
// Why: Debian 12's SUNDIALS 6.4 packages are built without optimization (objdump of
// libsundials_arkode.so.5 shows every N_V*_Serial loop keeping its counter and sum on the stack,
// and N_VWrmsNorm_Serial evaluating its sum twice through the SUNRsqrt macro). On the default
// drop those loops were ~10 % of a CVODE run (perf). SUNDIALS lets a user supply the operations
// of a vector through its ops table (the N_Vector API's extension point), and every vector
// CVODE or ARKODE clones from ours copies the table, so all of the integrators' vectors use them.
//
// Each operation computes what the N_Vector API specifies with the same arithmetic, element by
// element, as SUNDIALS' serial vector, so the integrators' results are bitwise unchanged:
//   - linear sum: a (x + y) when a == b, a (x - y) when a == -b (both for |a| != 1), a x + b y
//     otherwise (SUNDIALS' special cases with a or b = +-1 give the same bits as that form);
//   - reductions (weighted RMS norm, dot product, L1/L2 norms) add in index order, one sum.
// Elementwise operations on long vectors (2^15 entries and up) are split among the OpenMP
// threads; each element's expression is the same, so results do not depend on the thread count.
// The reductions stay one sequential sum, as SUNDIALS' are.
// The remaining operations (masks, constraint tests, fused and array operations, which these
// integrators do not call) stay SUNDIALS' own.
#pragma once

#include <nvector/nvector_serial.h>

namespace vdw {

// Replaces the element-loop operations of serial vector `v` (and of every clone made from it
// afterwards). `v` must be an NVECTOR_SERIAL vector.
void use_compiled_serial_ops(N_Vector v);

} // namespace vdw
