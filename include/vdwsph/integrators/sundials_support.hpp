// RAII owners for SUNDIALS handles and the one throwing check used after every SUNDIALS call.
// SUNDIALS types stay inside integrators/: the rest of the code sees raw state buffers.
#pragma once

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include <functional>
#include <stdexcept>
#include <string>

namespace vdw {

class SundialsError : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// Throws SundialsError("<call>: <flag name> (<flag>)") when flag < 0.
void check_sundials(int flag, const char *call, const char *(*flag_name)(long) = nullptr);

class SundialsContext {
public:
  SundialsContext();
  ~SundialsContext();
  SundialsContext(const SundialsContext &) = delete;
  SundialsContext &operator=(const SundialsContext &) = delete;
  SUNContext get() const { return ctx_; }

private:
  SUNContext ctx_ = nullptr;
};

// Wraps a rank's serial vector into one whose norms and dot products span every rank (src/mpi/:
// N_VMake_MPIPlusX); the wrapper does not own the serial vector.
using VectorWrap = std::function<N_Vector(N_Vector local, SUNContext ctx)>;

// An owned serial N_Vector of `length` entries (the ODE state), or with `wrap` that vector wrapped:
// get() is then the wrapper, data() and size() stay the local entries.
class SerialVector {
public:
  SerialVector(long length, const SundialsContext &ctx, const VectorWrap &wrap = {});
  ~SerialVector();
  SerialVector(const SerialVector &) = delete;
  SerialVector &operator=(const SerialVector &) = delete;
  N_Vector get() const { return v_; }
  double *data() const { return N_VGetArrayPointer(local_); }
  long size() const { return static_cast<long>(N_VGetLength(local_)); }

private:
  N_Vector local_ = nullptr, v_ = nullptr;
};

} // namespace vdw
