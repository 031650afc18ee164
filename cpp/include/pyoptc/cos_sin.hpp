#pragma once
// cos and sin of many angles in one loop that the compiler vectorizes. libm computes one angle per
// call, and those calls were 13 % of crba's time on a 50-dof humanoid.
#include <cmath>
#include <cstdint>
#include <cstring>

namespace pyoptc {

// c[i] = cos x[i] and s[i] = sin x[i] for i < n, within 2 ulp of libm (tests/cpp/test_cos_sin.cpp).
//   x = j pi/2 + r with |r| <= pi/4 and j = round(2 x / pi). Then r = ((x - j P1) - j P2) - j P3, where
//   pi/2 = P1 + P2 + P3 + O(1e-37) is split into 33, 33 and 53 bits (Cody & Waite 1980), so j P1 and
//   j P2 are exact for |j| < 2^20.
//   sin r and cos r come from their Taylor series to r^15 and r^16 (remainders below 5e-17 at
//   |r| = pi/4). cos r = 1 - r^2/2 + ... is summed with the rounding error of 1 - r^2/2 carried.
//   The quadrant j mod 4 swaps and negates them.
// Angles beyond |x| = 1000 rad (and non-finite ones) are left to libm.
inline void cos_sin(int n, const double* x, double* c, double* s) {
  constexpr double two_over_pi = 0x1.45f306dc9c883p-1, shifter = 0x1.8p52;  // t = y + 1.5 2^52: round(y)
  constexpr double P1 = 0x1.921fb544p+0, P2 = 0x1.0b4611a6p-34, P3 = 0x1.3198a2e037073p-69;
  constexpr double limit = 1000.0;
  for (int i = 0; i < n; ++i) {
    const double xi = std::abs(x[i]) <= limit ? x[i] : 0.0;  // (false for NaN)
    const double t = xi * two_over_pi + shifter;
    const double j = t - shifter;
    std::uint64_t bits;
    std::memcpy(&bits, &t, sizeof t);  // the low bits of t's mantissa are j's: 2^51 + j, so j mod 4
    const double r = ((xi - j * P1) - j * P2) - j * P3, z = r * r;
    const double sin_r =
        z == 0.0 ? r : r + r * z *  // (r itself for |r| < 1e-154, and the sign of a zero angle kept)
                (-1.0 / 6 + z * (1.0 / 120 + z * (-1.0 / 5040 + z * (1.0 / 362880 + z * (-1.0 / 39916800 +
                 z * (1.0 / 6227020800 + z * (-1.0 / 1307674368000)))))));
    const double half_z = 0.5 * z, w = 1.0 - half_z;
    const double cos_r =
        w + (((1.0 - w) - half_z) +
             z * z * (1.0 / 24 + z * (-1.0 / 720 + z * (1.0 / 40320 + z * (-1.0 / 3628800 + z * (1.0 / 479001600 +
                      z * (-1.0 / 87178291200 + z * (1.0 / 20922789888000))))))));
    // j mod 4 = 1: (cos, sin) = (-sin r, cos r); 2: (-cos r, -sin r); 3: (sin r, -cos r)
    const bool odd = bits & 1, sin_negative = bits & 2, cos_negative = (bits + 1) & 2;
    const double ci = odd ? sin_r : cos_r, si = odd ? cos_r : sin_r;
    c[i] = cos_negative ? -ci : ci;
    s[i] = sin_negative ? -si : si;
  }
  for (int i = 0; i < n; ++i)
    if (!(std::abs(x[i]) <= limit)) c[i] = std::cos(x[i]), s[i] = std::sin(x[i]);
}

}  // namespace pyoptc
