// Shared by the register_<area>.cpp files: Status -> Python exception, array helpers.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>

#include "fmcwtrack/core/status.hpp"

namespace fmcwtrack::bindings {

namespace py = pybind11;

// fmcwtrack._core.StatusError (a ValueError): raised for every non-OK Status.
py::object& status_error_type();

// Throws StatusError "context: field: message" (the context may be empty).
[[noreturn]] void raise_status(const Status& status, const std::string& context = "");

inline void check(const Status& status, const std::string& context = "") {
  if (!status.is_ok()) raise_status(status, context);
}

}  // namespace fmcwtrack::bindings
