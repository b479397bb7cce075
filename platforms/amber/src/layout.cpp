#include "layout.h"

#include <algorithm>

namespace squall::amber {
namespace {

uint32_t roundUp(uint32_t v, uint32_t a) { return (v + a - 1) / a * a; }

struct SizeAlign {
  uint32_t size = 0, align = 1;
};

// Appends the components of `t` placed at `base`; returns its size and base alignment.
SizeAlign place(const DataType& t, LayoutRule rule, uint32_t base, std::vector<Component>& out) {
  if (t.isStruct()) {
    // Rule 9: members at their own alignment; the struct aligned to its largest member (std140:
    // at least a vec4's), its size rounded up to that.
    uint32_t offset = 0, align = 1;
    for (const auto& m : t.members) {
      std::vector<Component> scratch;
      const SizeAlign probe = place(m.type, rule, 0, scratch);
      offset = roundUp(offset, probe.align);
      place(m.type, rule, base + offset, out);
      offset += probe.size;
      align = std::max(align, probe.align);
    }
    if (rule == LayoutRule::Std140) align = roundUp(align, 16);
    return {roundUp(offset, align), align};
  }
  const uint32_t n = scalarSize(t.scalar);
  // Rules 1-3: a scalar aligns to its size, a vec2 to 2N, a vec3 and a vec4 to 4N.
  const uint32_t vecAlign = t.rows == 1 ? n : (t.rows == 2 ? 2 * n : 4 * n);
  const uint32_t vecSize = t.rows * n;
  if (t.columns == 1) {
    for (uint32_t r = 0; r < t.rows; ++r) out.push_back({base + r * n, t.scalar});
    return {vecSize, vecAlign};
  }
  // Rule 5: a column-major matrix is an array of its column vectors (rule 4: std140 rounds the
  // column stride up to a vec4's).
  const uint32_t columnStride = rule == LayoutRule::Std140 ? roundUp(vecAlign, 16) : vecAlign;
  for (uint32_t c = 0; c < t.columns; ++c)
    for (uint32_t r = 0; r < t.rows; ++r) out.push_back({base + c * columnStride + r * n, t.scalar});
  return {columnStride * t.columns, columnStride};
}

}  // namespace

uint32_t scalarSize(Scalar s) {
  switch (s) {
    case Scalar::Int8: case Scalar::Uint8: return 1;
    case Scalar::Int16: case Scalar::Uint16: return 2;
    case Scalar::Int32: case Scalar::Uint32: case Scalar::Float: return 4;
    case Scalar::Int64: case Scalar::Uint64: case Scalar::Double: return 8;
  }
  return 4;
}

bool isFloat(Scalar s) { return s == Scalar::Float || s == Scalar::Double; }
bool isSigned(Scalar s) { return s == Scalar::Int8 || s == Scalar::Int16 || s == Scalar::Int32 || s == Scalar::Int64; }

bool parseDataType(std::string_view text, DataType& out) {
  DataType t;
  t.name = std::string(text);
  if (text.ends_with("[]")) {
    t.array = true;
    text.remove_suffix(2);
  }
  auto scalarOf = [](std::string_view s, Scalar& sc) {
    static constexpr std::pair<std::string_view, Scalar> kScalars[] = {
        {"int8", Scalar::Int8},     {"int16", Scalar::Int16},   {"int32", Scalar::Int32},
        {"int64", Scalar::Int64},   {"uint8", Scalar::Uint8},   {"uint16", Scalar::Uint16},
        {"uint32", Scalar::Uint32}, {"uint64", Scalar::Uint64}, {"float", Scalar::Float},
        {"double", Scalar::Double}};
    for (const auto& [n, v] : kScalars)
      if (n == s) {
        sc = v;
        return true;
      }
    return false;
  };
  if (scalarOf(text, t.scalar)) {
    out = std::move(t);
    return true;
  }
  const auto lt = text.find('<');
  if (lt == std::string_view::npos || !text.ends_with(">")) return false;
  const std::string_view head = text.substr(0, lt);
  if (!scalarOf(text.substr(lt + 1, text.size() - lt - 2), t.scalar)) return false;
  auto digit = [](char c, uint32_t& v) {
    if (c < '2' || c > '4') return false;
    v = uint32_t(c - '0');
    return true;
  };
  if (head.size() == 4 && head.starts_with("vec")) {
    if (!digit(head[3], t.rows)) return false;
  } else if (head.size() == 6 && head.starts_with("mat") && head[4] == 'x') {
    // matCxR: C columns, R rows (amber_script.md; as GLSL's matCxR).
    if (!digit(head[3], t.columns) || !digit(head[5], t.rows)) return false;
  } else {
    return false;
  }
  out = std::move(t);
  return true;
}

Layout layoutOf(const DataType& type, LayoutRule rule) {
  Layout l;
  const SizeAlign sa = place(type, rule, 0, l.components);
  // The buffer is an array of elements (rule 4): each at the element's alignment; a std140
  // array's stride rounds up to a vec4's.
  uint32_t align = sa.align;
  if (rule == LayoutRule::Std140 && (type.array || type.isStruct() || type.columns > 1)) align = roundUp(align, 16);
  l.stride = roundUp(sa.size, align);
  return l;
}

}  // namespace squall::amber
