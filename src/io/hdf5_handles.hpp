// RAII for the HDF5 C API, shared by the H5Part snapshot and checkpoint files (private to
// src/io/): a handle that closes its hid_t with the matching H5?close on every path out of a
// scope, and a guard that turns HDF5's own error-stack printing off for one public call (our
// exceptions carry the message) and restores it afterwards.
#pragma once

#include <hdf5.h>

#include <utility>

namespace vdw::io::hdf5 {

// Owns one hid_t and closes it with the matching H5?close on every path out of a scope.
class Handle {
public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Handle(const Handle &) = delete;
  Handle &operator=(const Handle &) = delete;
  Handle(Handle &&other) noexcept
      : id_(std::exchange(other.id_, H5I_INVALID_HID)), closer_(other.closer_) {}
  Handle &operator=(Handle &&other) noexcept {
    if (this != &other) {
      close();
      id_ = std::exchange(other.id_, H5I_INVALID_HID);
      closer_ = other.closer_;
    }
    return *this;
  }
  ~Handle() { close(); }

  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Returns the closer's status so that the final H5Fclose of a write can be checked.
  herr_t close() {
    herr_t status = 0;
    if (id_ >= 0 && closer_ != nullptr) {
      status = closer_(id_);
    }
    id_ = H5I_INVALID_HID;
    return status;
  }

private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

class QuietHdf5 {
public:
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  QuietHdf5(const QuietHdf5 &) = delete;
  QuietHdf5 &operator=(const QuietHdf5 &) = delete;
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }

private:
  H5E_auto2_t func_ = nullptr;
  void *data_ = nullptr;
};

} // namespace vdw::io::hdf5
