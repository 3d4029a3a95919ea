#include "python/py_progress.h"

#include "core/errors.h"

namespace py = pybind11;

namespace qc::python {

PyProgress::PyProgress(py::object callback, double interval_s)
    : callback_(std::move(callback)), interval_(interval_s) {}

void PyProgress::stage(const std::string& name, std::int64_t total) {
  stage_ = name;
  total_ = total;
  done_ = 0;
  call(true);
}

void PyProgress::advance(std::int64_t n) {
  done_ += n;
  call(done_ == total_);
}

void PyProgress::call(bool force) {
  const auto now = std::chrono::steady_clock::now();
  if (!force && now - last_ < interval_) return;
  last_ = now;
  bool cancel = false;
  {
    py::gil_scoped_acquire gil;
    try {
      py::object r = callback_(stage_, done_, total_);
      cancel = r.ptr() == Py_False;
    } catch (py::error_already_set&) {
      error_ = std::current_exception();
      cancel = true;
    }
  }
  if (cancel) throw Interrupted();
}

void PyProgress::rethrow_callback_error() {
  if (error_) {
    std::exception_ptr e = error_;
    error_ = nullptr;
    std::rethrow_exception(e);
  }
}

}  // namespace qc::python
