// Seeded Gaussian noise that repeats bit for bit on every platform: a 64-bit
// Mersenne Twister and the Box-Muller transform written out (the standard
// library's normal_distribution is not specified to the bit).
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace exemplar::sim {

class NormalNoise {
 public:
  explicit NormalNoise(uint64_t seed) : gen_(seed) {}

  // A sample of N(0, sigma^2); sigma 0 gives 0 and still advances the stream.
  double operator()(double sigma) {
    if (!have_spare_) {
      const double u1 = uniform_open(), u2 = uniform_open();
      const double r = std::sqrt(-2.0 * std::log(u1)), a = 2.0 * 3.14159265358979323846 * u2;
      spare_ = r * std::sin(a);
      have_spare_ = true;
      return sigma * r * std::cos(a);
    }
    have_spare_ = false;
    return sigma * spare_;
  }

 private:
  double uniform_open() { return (static_cast<double>(gen_() >> 11) + 0.5) * 0x1.0p-53; }  // (0, 1)

  std::mt19937_64 gen_;
  double spare_ = 0;
  bool have_spare_ = false;
};

}  // namespace exemplar::sim
