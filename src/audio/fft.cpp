#include "audio/fft.h"

#include <fftw3.h>

#include <mutex>
#include <new>

namespace troupe::audio {

namespace {
template <typename T>
T* fftw_array(size_t count) {
  void* p = fftw_malloc(sizeof(T) * (count == 0 ? 1 : count));
  if (!p) throw std::bad_alloc();
  return static_cast<T*>(p);
}
fftw_complex* as_fftw(Complex* p) { return reinterpret_cast<fftw_complex*>(p); }

// FFTW's planner is not thread-safe (only fftw_execute is): dataset preparation computes
// features on several threads, so plans are made and destroyed one at a time.
std::mutex& planner_mutex() {
  static std::mutex mutex;
  return mutex;
}
}  // namespace

RealFft::RealFft(size_t n)
    : n_(n), real_(fftw_array<double>(n)), spectrum_(fftw_array<Complex>(n / 2 + 1)) {
  const int size = static_cast<int>(n);
  std::lock_guard<std::mutex> lock(planner_mutex());
  forward_plan_ = fftw_plan_dft_r2c_1d(size, real_, as_fftw(spectrum_), FFTW_ESTIMATE);
  inverse_plan_ = fftw_plan_dft_c2r_1d(size, as_fftw(spectrum_), real_, FFTW_ESTIMATE);
}

RealFft::~RealFft() {
  std::lock_guard<std::mutex> lock(planner_mutex());
  fftw_destroy_plan(static_cast<fftw_plan>(forward_plan_));
  fftw_destroy_plan(static_cast<fftw_plan>(inverse_plan_));
  fftw_free(real_);
  fftw_free(spectrum_);
}

void RealFft::forward() { fftw_execute(static_cast<fftw_plan>(forward_plan_)); }
void RealFft::inverse() { fftw_execute(static_cast<fftw_plan>(inverse_plan_)); }

ComplexFft::ComplexFft(size_t n) : n_(n), data_(fftw_array<Complex>(n)) {
  std::lock_guard<std::mutex> lock(planner_mutex());
  plan_ = fftw_plan_dft_1d(static_cast<int>(n), as_fftw(data_), as_fftw(data_), FFTW_FORWARD, FFTW_ESTIMATE);
}

ComplexFft::~ComplexFft() {
  std::lock_guard<std::mutex> lock(planner_mutex());
  fftw_destroy_plan(static_cast<fftw_plan>(plan_));
  fftw_free(data_);
}

void ComplexFft::forward() { fftw_execute(static_cast<fftw_plan>(plan_)); }

}  // namespace troupe::audio
