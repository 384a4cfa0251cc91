// fmcwtrack._core: the one extension module. Each area registers itself from its own file.
#include <pybind11/pybind11.h>

#include "common.hpp"

namespace fmcwtrack::bindings {

py::object& status_error_type() {
  static py::object type;
  return type;
}

void raise_status(const Status& status, const std::string& context) {
  std::string msg = context;
  if (status.field() != nullptr && status.field()[0] != '\0') {
    if (!msg.empty()) msg += ": ";
    msg += status.field();
  }
  if (!msg.empty()) msg += ": ";
  msg += status.message();
  PyErr_SetString(status_error_type().ptr(), msg.c_str());
  throw py::error_already_set();
}

void register_config(py::module_& m);
void register_io(py::module_& m);
void register_detect(py::module_& m);
void register_cluster(py::module_& m);
void register_ego(py::module_& m);
void register_track(py::module_& m);
void register_chain(py::module_& m);

}  // namespace fmcwtrack::bindings

PYBIND11_MODULE(_core, m) {
  namespace fb = fmcwtrack::bindings;
  m.doc() = "fmcwtrack C++ core";
  m.attr("__version__") = FMCWTRACK_VERSION;
#if defined(FMCWTRACK_FFT_FFTW)
  m.attr("fft_backend") = "fftw";
#else
  m.attr("fft_backend") = "eigen";
#endif
  fb::status_error_type() = pybind11::reinterpret_borrow<pybind11::object>(
      PyErr_NewException("fmcwtrack._core.StatusError", PyExc_ValueError, nullptr));
  m.attr("StatusError") = fb::status_error_type();
  fb::register_config(m);
  fb::register_io(m);
  fb::register_detect(m);
  fb::register_cluster(m);
  fb::register_ego(m);
  fb::register_track(m);
  fb::register_chain(m);
}
