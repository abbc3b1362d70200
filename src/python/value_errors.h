// The one exception translation of the Python modules: forage's input errors (a bad
// override, a run directory that is not a saved team) raise ValueError with the message.
#pragma once

#include <pybind11/pybind11.h>

#include <exception>

namespace forage {

template <typename... Errors>
void RaiseAsValueError() {
  pybind11::register_exception_translator([](std::exception_ptr p) {
    if (!p) return;
    try {
      std::rethrow_exception(p);
    } catch (const std::exception& e) {
      // Only ERRORS become ValueError; anything else goes on to pybind11's own translators.
      if (!(dynamic_cast<const Errors*>(&e) || ...)) throw;
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
}

}  // namespace forage
