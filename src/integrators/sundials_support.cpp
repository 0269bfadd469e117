#include "vdwsph/integrators/sundials_support.hpp"

#include "vdwsph/integrators/serial_vector_ops.hpp"

namespace vdw {

void check_sundials(int flag, const char *call, const char *(*flag_name)(long)) {
  if (flag >= 0)
    return;
  std::string msg = std::string(call) + " failed: ";
  msg += flag_name ? flag_name(flag) : "flag";
  msg += " (" + std::to_string(flag) + ")";
  throw SundialsError(msg);
}

SundialsContext::SundialsContext() {
  check_sundials(SUNContext_Create(nullptr, &ctx_), "SUNContext_Create");
}
SundialsContext::~SundialsContext() { SUNContext_Free(&ctx_); }

SerialVector::SerialVector(long length, const SundialsContext &ctx, const VectorWrap &wrap)
    : local_(N_VNew_Serial(length, ctx.get())) {
  if (!local_)
    throw SundialsError("N_VNew_Serial(" + std::to_string(length) + ") failed");
  use_compiled_serial_ops(local_);
  v_ = wrap ? wrap(local_, ctx.get()) : local_;
  if (!v_) {
    N_VDestroy(local_);
    throw SundialsError("wrapping the state vector of " + std::to_string(length) +
                        " entries failed");
  }
}
SerialVector::~SerialVector() {
  if (v_ != local_)
    N_VDestroy(v_);
  N_VDestroy(local_);
}

} // namespace vdw
