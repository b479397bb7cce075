// AmberScript data types (amber_script.md, "Data Types") and their byte layout in a buffer under
// std140 or std430 (GLSL 4.60 spec, 7.6.2.2 "Standard Uniform Block Layout"): the rules the
// shader reading the buffer applies, so the bytes a script writes are the bytes its shader reads.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace squall::amber {

enum class Scalar { Int8, Int16, Int32, Int64, Uint8, Uint16, Uint32, Uint64, Float, Double };
uint32_t scalarSize(Scalar s);
bool isFloat(Scalar s);
bool isSigned(Scalar s);

struct DataType {
  std::string name;  // as written, for messages
  Scalar scalar = Scalar::Float;
  uint32_t rows = 1;     // vector size, or a matrix's rows
  uint32_t columns = 1;  // a matrix's columns (1: scalar or vector)
  bool array = false;    // written with [] (a std140 array pads its elements to 16 bytes)
  struct Member;
  std::vector<Member> members;  // a STRUCT (scalar/rows/columns unused)
  bool isStruct() const { return !members.empty(); }
};
struct DataType::Member {
  std::string name;
  DataType type;
};

// Parses "float", "vec3<float>", "mat2x2<float>", "int32[]" (not STRUCTs: the parser looks
// those up by name). Returns false when the text is not a data type.
bool parseDataType(std::string_view text, DataType& out);

enum class LayoutRule { Std140, Std430 };

// One value of an element: its byte offset in the element and its scalar type, in the order a
// script lists values (a matrix column by column).
struct Component {
  uint32_t offset = 0;
  Scalar scalar = Scalar::Float;
};

struct Layout {
  std::vector<Component> components;
  uint32_t stride = 0;  // bytes per element (the buffer is an array of elements)
};

Layout layoutOf(const DataType& type, LayoutRule rule);

}  // namespace squall::amber
