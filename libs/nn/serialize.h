// Named binary records for checkpoints of parameters and optimizer state.
//
// A record is: the 4 bytes "RNN1", u32 name length, the name, u32 type code (1 float32,
// 2 float64, 3 int64), u64 element count, then the elements, all little-endian (the only byte
// order rdip builds for). A checkpoint is a sequence of records read back in the order written.
// Readers check name, type and count against what the caller expects and return an Error that
// says which differed; on error the destination is unchanged. Streams are the caller's; these
// functions are as thread-safe as the streams.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string_view>

#include "core/result.h"
#include "nn/types.h"

namespace rdip::nn {

template <class S>
Status write_record(std::ostream& out, std::string_view name, const S* data, Index count);
template <class S>
Status read_record(std::istream& in, std::string_view name, S* data, Index count);

// Reads a record whose element count is not known in advance (at most max_count elements).
Result<Vector<std::int64_t>> read_int64_record(std::istream& in, std::string_view name,
                                              Index max_count);

}  // namespace rdip::nn
