#include "nn/serialize.h"

#include <bit>
#include <cstring>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

namespace rdip::nn {

static_assert(std::endian::native == std::endian::little, "records are little-endian");

namespace {

constexpr char kMagic[4] = {'R', 'N', 'N', '1'};

template <class S>
constexpr std::uint32_t type_code();
template <>
constexpr std::uint32_t type_code<float>() { return 1; }
template <>
constexpr std::uint32_t type_code<double>() { return 2; }
template <>
constexpr std::uint32_t type_code<std::int64_t>() { return 3; }

const char* type_name(std::uint32_t code) {
  switch (code) {
    case 1: return "float32";
    case 2: return "float64";
    case 3: return "int64";
    default: return "unknown";
  }
}

template <class T>
void put(std::ostream& out, const T& v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
bool get(std::istream& in, T& v) {
  return static_cast<bool>(in.read(reinterpret_cast<char*>(&v), sizeof(T)));
}

struct Header {
  std::string name;
  std::uint32_t type = 0;
  std::uint64_t count = 0;
};

Result<Header> read_header(std::istream& in, std::string_view expected) {
  char magic[4];
  const std::string where = "record '" + std::string(expected) + "'";
  if (!in.read(magic, 4)) return Error{where + ": stream ended before the record"};
  if (std::memcmp(magic, kMagic, 4) != 0) return Error{where + ": not an rdip::nn record"};
  Header h;
  std::uint32_t len = 0;
  if (!get(in, len) || len > 4096) return Error{where + ": bad name length"};
  h.name.resize(len);
  if (!in.read(h.name.data(), len) || !get(in, h.type) || !get(in, h.count)) {
    return Error{where + ": truncated header"};
  }
  if (h.name != expected) return Error{where + ": found record '" + h.name + "' instead"};
  return h;
}

}  // namespace

template <class S>
Status write_record(std::ostream& out, std::string_view name, const S* data, Index count) {
  out.write(kMagic, 4);
  put(out, static_cast<std::uint32_t>(name.size()));
  out.write(name.data(), static_cast<std::streamsize>(name.size()));
  put(out, type_code<S>());
  put(out, static_cast<std::uint64_t>(count));
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(count * sizeof(S)));
  if (!out) return Error{"record '" + std::string(name) + "': write failed"};
  return Status::Ok();
}

template <class S>
Status read_record(std::istream& in, std::string_view name, S* data, Index count) {
  auto h = read_header(in, name);
  if (!h) return h.status();
  const std::string where = "record '" + std::string(name) + "'";
  if (h->type != type_code<S>()) {
    return Error{where + ": holds " + type_name(h->type) + ", expected " +
                 type_name(type_code<S>())};
  }
  if (h->count != static_cast<std::uint64_t>(count)) {
    return Error{where + ": holds " + std::to_string(h->count) + " values, expected " +
                 std::to_string(count)};
  }
  // Read into a scratch buffer so that a truncated record leaves the destination unchanged.
  std::vector<S> tmp(static_cast<std::size_t>(count));
  if (!in.read(reinterpret_cast<char*>(tmp.data()),
               static_cast<std::streamsize>(count * sizeof(S)))) {
    return Error{where + ": truncated data"};
  }
  std::memcpy(data, tmp.data(), tmp.size() * sizeof(S));
  return Status::Ok();
}

Result<Vector<std::int64_t>> read_int64_record(std::istream& in, std::string_view name,
                                              Index max_count) {
  auto h = read_header(in, name);
  if (!h) return Error{h.message()};
  const std::string where = "record '" + std::string(name) + "'";
  if (h->type != type_code<std::int64_t>()) {
    return Error{where + ": holds " + std::string(type_name(h->type)) + ", expected int64"};
  }
  if (h->count > static_cast<std::uint64_t>(max_count)) {
    return Error{where + ": holds " + std::to_string(h->count) + " values, at most " +
                 std::to_string(max_count) + " expected"};
  }
  Vector<std::int64_t> v(static_cast<Index>(h->count));
  if (!in.read(reinterpret_cast<char*>(v.data()),
               static_cast<std::streamsize>(h->count * sizeof(std::int64_t)))) {
    return Error{where + ": truncated data"};
  }
  return v;
}

template Status write_record<float>(std::ostream&, std::string_view, const float*, Index);
template Status write_record<double>(std::ostream&, std::string_view, const double*, Index);
template Status write_record<std::int64_t>(std::ostream&, std::string_view, const std::int64_t*,
                                           Index);
template Status read_record<float>(std::istream&, std::string_view, float*, Index);
template Status read_record<double>(std::istream&, std::string_view, double*, Index);
template Status read_record<std::int64_t>(std::istream&, std::string_view, std::int64_t*, Index);

}  // namespace rdip::nn
