#pragma once
// Thin RAII wrappers over FFTW (double precision). numpy's pocketfft also works in double, so
// results agree with librosa to rounding. Each object owns one plan and its aligned buffers;
// plans are created with FFTW_ESTIMATE, which is fast enough to make one per call site.
#include <complex>
#include <cstddef>
#include <memory>

namespace troupe::audio {

using Complex = std::complex<double>;

// Real-to-complex forward transform of length n (n/2 + 1 outputs) and its inverse.
class RealFft {
 public:
  explicit RealFft(size_t n);
  ~RealFft();
  RealFft(const RealFft&) = delete;
  RealFft& operator=(const RealFft&) = delete;

  size_t size() const { return n_; }
  // Fill real_buffer() with n samples, then forward() leaves n/2 + 1 bins in spectrum_buffer().
  double* real_buffer() { return real_; }
  Complex* spectrum_buffer() { return spectrum_; }
  void forward();
  // Unnormalised inverse (like FFTW): spectrum_buffer() -> real_buffer() scaled by n.
  void inverse();

 private:
  size_t n_;
  double* real_;
  Complex* spectrum_;
  void* forward_plan_;
  void* inverse_plan_;
};

// Complex-to-complex forward transform of length n, in place on buffer().
class ComplexFft {
 public:
  explicit ComplexFft(size_t n);
  ~ComplexFft();
  ComplexFft(const ComplexFft&) = delete;
  ComplexFft& operator=(const ComplexFft&) = delete;

  Complex* buffer() { return data_; }
  void forward();

 private:
  size_t n_;
  Complex* data_;
  void* plan_;
};

}  // namespace troupe::audio
