// A branch-free double sin/cos that compilers vectorise across SIMD lanes (std::sin does not,
// without -ffast-math). Cody-Waite reduction by pi/2 in three parts and the Cephes minimax
// polynomials on [-pi/4, pi/4] (S. L. Moshier, Cephes Math Library, sin.c). Accurate to a few
// ulp for |x| < 1e6, which covers any angle a 10 s episode reaches; fast_trig_test checks it
// against std::sin/std::cos. The plain reference kernel is StdTrig (dynamics.h).
#pragma once

#include <cstdint>
#include <cstring>

namespace rdip::model {

struct FastTrig {
  static inline void sincos(double x, double& s, double& c) {
    constexpr double two_over_pi = 0.63661977236758134308;
    constexpr double pio2_1 = 1.57079625129699707031;      // pi/2 split in three (Cephes DP1..3 x 2)
    constexpr double pio2_2 = 7.54978941586159635336e-8;
    constexpr double pio2_3 = 5.39030285815811905290e-15;
    constexpr double round_magic = 6755399441055744.0;     // 1.5 * 2^52: adding it rounds to integer
    const double shifted = x * two_over_pi + round_magic;
    const double q = shifted - round_magic;
    std::int64_t qi;
    std::memcpy(&qi, &shifted, sizeof qi);  // low mantissa bits hold q mod 2^51
    const double r = ((x - q * pio2_1) - q * pio2_2) - q * pio2_3;
    const double z = r * r;
    const double ps = ((((( 1.58962301576546568060e-10 * z - 2.50507477628578072866e-8) * z +
                         2.75573136213857245213e-6) * z - 1.98412698295895385996e-4) * z +
                       8.33333333332211858878e-3) * z - 1.66666666666666307295e-1);
    const double pc = ((((( -1.13585365213876817300e-11 * z + 2.08757008419747316778e-9) * z -
                         2.75573141792967388112e-7) * z + 2.48015872888517045348e-5) * z -
                       1.38888888888730564116e-3) * z + 4.16666666666665929218e-2);
    const double sr = r + r * z * ps;
    const double cr = 1.0 - 0.5 * z + z * z * pc;
    // x = r + q pi/2: rotate (sin r, cos r) by the quadrant q mod 4. Done on the bits (select by
    // mask, flip the sign bit) so that the lane loop stays free of branches and vectorises.
    const std::int64_t odd = -(qi & 1);                      // all ones when q is odd
    const std::int64_t flip_s = (qi & 2) << 62;              // sign bit when q mod 4 is 2 or 3
    const std::int64_t flip_c = ((qi + 1) & 2) << 62;        // sign bit when q mod 4 is 1 or 2
    std::int64_t sb, cb;
    std::memcpy(&sb, &sr, sizeof sb);
    std::memcpy(&cb, &cr, sizeof cb);
    const std::int64_t s_bits = ((cb & odd) | (sb & ~odd)) ^ flip_s;
    const std::int64_t c_bits = ((sb & odd) | (cb & ~odd)) ^ flip_c;
    std::memcpy(&s, &s_bits, sizeof s);
    std::memcpy(&c, &c_bits, sizeof c);
  }
};

}  // namespace rdip::model
