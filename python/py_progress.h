// A qc::Progress that forwards the pipeline's stages to a Python callable, for remesh(progress=...).
//
// callback(stage: str, done: int, total: int) is called with the GIL re-acquired, on the thread
// that runs the pipeline: at every new stage and then at most every `interval_s` seconds of
// advances (total = 0 when the stage has no step count). A return value of False (exactly False,
// not None) cancels: the hook throws qc::Interrupted, which unwinds the pipeline and reaches
// Python as KeyboardInterrupt. An exception raised by the callback cancels the same way and is
// re-raised in place of KeyboardInterrupt by rethrow_callback_error(). Cancellation latency is the
// time between two progress calls of the pipeline (one alignment / isotropic / relaxation
// iteration, one post-processing phase).
#pragma once

#include "core/progress.h"

#include <pybind11/pybind11.h>

#include <chrono>
#include <exception>
#include <string>

namespace qc::python {

class PyProgress : public Progress {
 public:
  PyProgress(pybind11::object callback, double interval_s);
  void stage(const std::string& name, std::int64_t total) override;
  void advance(std::int64_t n) override;
  /// After the C++ call returned or threw (GIL held): re-raises the callback's own exception.
  void rethrow_callback_error();

 private:
  void call(bool force);
  pybind11::object callback_;
  std::chrono::duration<double> interval_;
  std::chrono::steady_clock::time_point last_{};
  std::string stage_;
  std::int64_t total_ = 0, done_ = 0;
  std::exception_ptr error_;
};

}  // namespace qc::python
