// Polyak averaging of target networks (sb3's polyak_update): target = (1 - tau) target + tau source,
// computed as target * (1 - tau) then + tau * source, over whole parameter buffers (an Mlp's
// params()). tau = 1 copies. Sizes must match (asserted). Never allocates.
#pragma once

#include "nn/types.h"

namespace rdip::nn {

template <class S>
void polyak_update(VectorRef<S> target, const ConstVectorRef<S>& source, double tau);

extern template void polyak_update<float>(VectorRef<float>, const ConstVectorRef<float>&, double);
extern template void polyak_update<double>(VectorRef<double>, const ConstVectorRef<double>&,
                                           double);

}  // namespace rdip::nn
