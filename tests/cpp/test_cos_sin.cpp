// The vectorized cos and sin (crba's joint angles) against libm, ulp by ulp.
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <doctest/doctest.h>

#include "pyoptc/cos_sin.hpp"

namespace {

// |a - b| in units in the last place of b (0 when both are the same NaN or the same zero)
double ulps(double a, double b) {
  if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b) ? 0.0 : INFINITY;
  if (a == b) return std::signbit(a) == std::signbit(b) ? 0.0 : INFINITY;
  const double ulp = std::nextafter(std::abs(b), INFINITY) - std::abs(b);
  return std::abs(a - b) / ulp;
}

}  // namespace

TEST_CASE("cos_sin equals libm's cos and sin to 1 ulp, near multiples of pi/2, zeros, beyond its range") {
  std::vector<double> x;
  std::mt19937_64 rng(3);
  for (const double range : {1e-300, 1e-8, 0.78, 3.2, 20.0, 999.0, 1e6}) {
    std::uniform_real_distribution<double> uniform(-range, range);
    for (int i = 0; i < 20000; ++i) x.push_back(uniform(rng));
  }
  for (int j = -640; j <= 640; ++j) {  // the reduction's hardest inputs: x next to j pi/2 (|r| ~ 1e-17)
    const double v = j * (M_PI / 2);
    x.insert(x.end(), {v, std::nextafter(v, INFINITY), std::nextafter(v, -INFINITY), j * (M_PI / 4)});
  }
  const double tiny = std::numeric_limits<double>::denorm_min();
  x.insert(x.end(), {0.0, -0.0, tiny, -tiny, 1000.0, -1000.0, std::nextafter(1000.0, INFINITY), 1e300,
                     INFINITY, -INFINITY, std::numeric_limits<double>::quiet_NaN()});
  const int n = static_cast<int>(x.size());
  std::vector<double> c(n), s(n);
  pyoptc::cos_sin(n, x.data(), c.data(), s.data());
  double worst_cos = 0.0, worst_sin = 0.0;
  for (int i = 0; i < n; ++i) {
    worst_cos = std::max(worst_cos, ulps(c[i], std::cos(x[i])));
    worst_sin = std::max(worst_sin, ulps(s[i], std::sin(x[i])));
  }
  CHECK(worst_cos <= 1.0);
  CHECK(worst_sin <= 1.0);
  // the parts of pi/2 sum to it: cos(pi/2 as a double) is the double's distance to pi/2, 6.123e-17
  const double half_pi = M_PI / 2;
  pyoptc::cos_sin(1, &half_pi, c.data(), s.data());
  CHECK(std::abs(c[0] - 6.123233995736766e-17) < 1e-32);
}
