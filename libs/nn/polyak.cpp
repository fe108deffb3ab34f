#include "nn/polyak.h"

#include <cassert>

namespace rdip::nn {

template <class S>
void polyak_update(VectorRef<S> target, const ConstVectorRef<S>& source, double tau) {
  assert(target.size() == source.size());
  const S keep = static_cast<S>(1.0 - tau), take = static_cast<S>(tau);
  target = target * keep + take * source;
}

template void polyak_update<float>(VectorRef<float>, const ConstVectorRef<float>&, double);
template void polyak_update<double>(VectorRef<double>, const ConstVectorRef<double>&, double);

}  // namespace rdip::nn
