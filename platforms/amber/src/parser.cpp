// The AmberScript parser: amber_script.md of google/amber (commands, buffers, pipelines,
// expectations), for the subset README.md lists. Every error names the file and line; a command
// or feature of AmberScript outside the subset stops the parse and makes the script skipped,
// naming it (Script::skip); a word that is no AmberScript command at all is an error.
#include "layout.h"
#include "script.h"
#include "shaders.h"

#include <squall/amber.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

namespace squall::amber {
namespace {

// ---------------------------------------------------------------------------------------------
// Tokens: runs of non-blank characters; '#' starts a comment to the end of the line (outside
// shader sources, which are read as raw lines up to END).
struct Token {
  std::string text;
  int line = 0;  // 1-based; 0: the end of the file
};

class Lexer {
 public:
  explicit Lexer(std::string_view text) {
    size_t b = 0;
    while (b <= text.size()) {
      size_t e = text.find('\n', b);
      if (e == std::string_view::npos) e = text.size();
      std::string_view l = text.substr(b, e - b);
      if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
      lines_.push_back(l);
      if (e == text.size()) break;
      b = e + 1;
    }
  }
  int lineCount() const { return static_cast<int>(lines_.size()); }
  std::string_view lineText(int line) const {
    return line >= 1 && line <= lineCount() ? lines_[size_t(line - 1)] : std::string_view{};
  }

  // The next token without consuming it (text empty, line 0 at the end of the file).
  const Token& peek() {
    if (!peeked_) {
      next_ = scan();
      peeked_ = true;
    }
    return next_;
  }
  Token next() {
    peek();
    peeked_ = false;
    return next_;
  }
  bool atEnd() { return peek().line == 0; }
  // A next token on this line.
  bool onLine(int line) { return peek().line == line; }

  // The raw lines after `afterLine` up to a line whose first word is END (consumed; the rest of
  // that line is tokenized as usual). Returns false when the file ends first.
  bool rawUntilEnd(int afterLine, std::string& text, int& endLine) {
    peeked_ = false;
    for (size_t i = size_t(afterLine); i < lines_.size(); ++i) {
      std::string_view l = lines_[i];
      const size_t b = l.find_first_not_of(" \t");
      if (b != std::string_view::npos && l.substr(b).starts_with("END") &&
          (l.size() == b + 3 || l[b + 3] == ' ' || l[b + 3] == '\t' || l[b + 3] == '#')) {
        endLine = int(i) + 1;
        li_ = i;
        col_ = b + 3;
        return true;
      }
      text.append(l);
      text.push_back('\n');
    }
    li_ = lines_.size();
    col_ = 0;
    return false;
  }

 private:
  Token scan() {
    while (li_ < lines_.size()) {
      std::string_view l = lines_[li_];
      while (col_ < l.size() && (l[col_] == ' ' || l[col_] == '\t')) ++col_;
      if (col_ >= l.size() || l[col_] == '#') {
        ++li_;
        col_ = 0;
        continue;
      }
      const size_t b = col_;
      while (col_ < l.size() && l[col_] != ' ' && l[col_] != '\t') ++col_;
      return {std::string(l.substr(b, col_ - b)), int(li_) + 1};
    }
    return {};
  }
  std::vector<std::string_view> lines_;
  size_t li_ = 0, col_ = 0;
  Token next_;
  bool peeked_ = false;
};

// Thrown to stop at the first unsupported command or feature (Script::skip holds why).
struct Unsupported {};

// ---------------------------------------------------------------------------------------------
// Numbers: std::from_chars, whole token, range-checked. Integers may be hex (0x...): amber_script.md,
// "Number literals".
bool parseU64(std::string_view s, uint64_t& v) {
  int base = 10;
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
    s.remove_prefix(2);
    base = 16;
  }
  if (s.empty()) return false;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v, base);
  return ec == std::errc() && p == s.data() + s.size();
}
bool parseI64(std::string_view s, int64_t& v) {
  const bool neg = !s.empty() && s[0] == '-';
  uint64_t u = 0;
  if (!parseU64(neg ? s.substr(1) : s, u)) return false;
  if (neg) {
    if (u > uint64_t(std::numeric_limits<int64_t>::max()) + 1) return false;
    v = u == uint64_t(std::numeric_limits<int64_t>::max()) + 1 ? std::numeric_limits<int64_t>::min() : -int64_t(u);
  } else {
    if (u > uint64_t(std::numeric_limits<int64_t>::max())) return false;
    v = int64_t(u);
  }
  return true;
}
bool parseDouble(std::string_view s, double& v) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && p == s.data() + s.size() && std::isfinite(v);
}
bool isNumber(std::string_view s) {
  double d;
  int64_t i;
  return parseDouble(s, d) || parseI64(s, i);
}

template <class T>
void store(std::vector<std::byte>& bytes, uint64_t offset, T v) {
  std::memcpy(bytes.data() + offset, &v, sizeof v);
}

// Writes one value of `scalar` at `offset`; false when the text is not such a value.
bool writeValue(std::vector<std::byte>& bytes, uint64_t offset, Scalar scalar, std::string_view text) {
  if (offset + scalarSize(scalar) > bytes.size()) return false;
  if (isFloat(scalar)) {
    double d = 0;
    uint64_t bits = 0;
    if (text.starts_with("0x") && parseU64(text, bits)) {  // a hex value: the bits (amber_script.md, "Buffers")
      if (scalar == Scalar::Float) {
        if (bits > 0xffffffffu) return false;
        store(bytes, offset, uint32_t(bits));
      } else {
        store(bytes, offset, bits);
      }
      return true;
    }
    if (!parseDouble(text, d)) return false;
    if (scalar == Scalar::Float) {
      if (std::fabs(d) > double(std::numeric_limits<float>::max())) return false;
      store(bytes, offset, float(d));
    } else {
      store(bytes, offset, d);
    }
    return true;
  }
  const uint32_t size = scalarSize(scalar);
  if (isSigned(scalar)) {
    int64_t v = 0;
    if (!parseI64(text, v)) {
      // a hex bit pattern for a signed type
      uint64_t u = 0;
      if (!text.starts_with("0x") || !parseU64(text, u)) return false;
      if (size < 8 && u >> (8 * size)) return false;
      v = int64_t(u);
    } else if (size < 8) {
      const int64_t lo = -(int64_t(1) << (8 * size - 1)), hi = (int64_t(1) << (8 * size - 1)) - 1;
      if (v < lo || v > hi) return false;
    }
    switch (size) {
      case 1: store(bytes, offset, int8_t(v)); break;
      case 2: store(bytes, offset, int16_t(v)); break;
      case 4: store(bytes, offset, int32_t(v)); break;
      default: store(bytes, offset, v); break;
    }
    return true;
  }
  uint64_t u = 0;
  if (!parseU64(text, u)) return false;
  if (size < 8 && u >> (8 * size)) return false;
  switch (size) {
    case 1: store(bytes, offset, uint8_t(u)); break;
    case 2: store(bytes, offset, uint16_t(u)); break;
    case 4: store(bytes, offset, uint32_t(u)); break;
    default: store(bytes, offset, u); break;
  }
  return true;
}

const char* scalarName(Scalar s) {
  switch (s) {
    case Scalar::Int8: return "int8";
    case Scalar::Int16: return "int16";
    case Scalar::Int32: return "int32";
    case Scalar::Int64: return "int64";
    case Scalar::Uint8: return "uint8";
    case Scalar::Uint16: return "uint16";
    case Scalar::Uint32: return "uint32";
    case Scalar::Uint64: return "uint64";
    case Scalar::Float: return "float";
    case Scalar::Double: return "double";
  }
  return "?";
}

// The words that are AmberScript top-level commands (amber_script.md): those outside the subset
// make a script skipped; any other word is an error.
const char* const kAmberCommands[] = {"SHADER", "BUFFER", "IMAGE", "SAMPLER", "STRUCT", "PIPELINE", "DERIVE_PIPELINE",
                                      "CLEAR_COLOR", "CLEAR_DEPTH", "CLEAR_STENCIL", "CLEAR", "RUN", "EXPECT",
                                      "REPEAT", "COPY", "DEVICE_FEATURE", "DEVICE_EXTENSION", "INSTANCE_EXTENSION",
                                      "SET", "DEBUG", "VIRTUAL_FILE", "DEVICE_PROPERTY"};

bool isAmberCommand(const std::string& w) {
  return std::find_if(std::begin(kAmberCommands), std::end(kAmberCommands), [&](const char* c) { return w == c; }) !=
         std::end(kAmberCommands);
}

// ---------------------------------------------------------------------------------------------
class Parser {
 public:
  Parser(std::string_view text, std::string file) : lex_(text), file_(std::move(file)) { script_.file = file_; }

  Script parse() {
    if (lex_.lineText(1).substr(0, 7) != "#!amber")
      fail(1, "not an AmberScript file: the first line is not \"#!amber\" (amber_script.md, \"Specification\")");
    try {
      while (!lex_.atEnd()) {
        std::vector<Command> cmds;
        topLevel(cmds, false);
        for (auto& c : cmds) script_.commands.push_back(std::move(c));
      }
    } catch (const Unsupported&) {
      // Script::skip says why; the rest of the file is not read.
    }
    return std::move(script_);
  }

 private:
  [[noreturn]] void fail(int line, const std::string& msg) {
    throw Error(file_ + ":" + std::to_string(line ? line : lex_.lineCount()) + ": " + msg);
  }
  [[noreturn]] void unsupported(int line, const std::string& what) {
    script_.skip = file_ + ":" + std::to_string(line) + ": " + what + " is not supported by squall amber";
    throw Unsupported{};
  }

  Token word(const Token& after, const char* what) {
    if (!lex_.onLine(after.line))
      fail(after.line, "'" + after.text + "' needs " + what + (lex_.atEnd() ? " (the file ends here)" : " on the same line"));
    return lex_.next();
  }
  void expectWord(const Token& after, const char* keyword) {
    const Token t = word(after, keyword);
    if (t.text != keyword) fail(t.line, "expected " + std::string(keyword) + " after '" + after.text + "', found '" + t.text + "'");
  }
  uint32_t u32(const Token& after, const char* what) {
    const Token t = word(after, what);
    uint64_t v = 0;
    if (!parseU64(t.text, v) || v > 0xffffffffu)
      fail(t.line, std::string(what) + " must be an unsigned 32-bit integer, not '" + t.text + "'");
    return uint32_t(v);
  }
  double number(const Token& after, const char* what) {
    const Token t = word(after, what);
    double v = 0;
    if (!parseDouble(t.text, v)) fail(t.line, std::string(what) + " must be a number, not '" + t.text + "'");
    return v;
  }
  void endOfLine(const Token& cmd) {
    if (lex_.onLine(cmd.line)) {
      const Token t = lex_.next();
      fail(t.line, "unexpected '" + t.text + "' after " + cmd.text);
    }
  }
  bool onOff(const Token& after) {
    const Token t = word(after, "on or off");
    if (t.text == "on") return true;
    if (t.text == "off") return false;
    fail(t.line, "'" + after.text + "' takes on or off, not '" + t.text + "'");
  }

  template <class T>
  int find(const std::vector<T>& v, const std::string& name) {
    for (size_t i = 0; i < v.size(); ++i)
      if (v[i].name == name) return int(i);
    return -1;
  }
  int bufferRef(const Token& t, const char* role) {
    const int i = find(script_.buffers, t.text);
    if (i < 0) fail(t.line, std::string(role) + " '" + t.text + "' is not a declared BUFFER or IMAGE");
    return i;
  }
  int pipelineRef(const Token& t) {
    const int i = find(script_.pipelines, t.text);
    if (i < 0) fail(t.line, "pipeline '" + t.text + "' is not declared");
    return i;
  }
  void checkNewName(const Token& t, const char* kind) {
    if (find(script_.buffers, t.text) >= 0 || find(script_.shaders, t.text) >= 0 ||
        find(script_.samplers, t.text) >= 0 || find(script_.pipelines, t.text) >= 0 || structs_.count(t.text))
      fail(t.line, std::string(kind) + " '" + t.text + "': the name is already declared");
  }

  // ---- top level
  void topLevel(std::vector<Command>& out, bool inRepeat) {
    const Token t = lex_.next();
    const std::string& w = t.text;
    if (inRepeat && w != "CLEAR" && w != "CLEAR_COLOR" && w != "CLEAR_DEPTH" && w != "EXPECT" && w != "RUN" &&
        w != "COPY" && w != "CLEAR_STENCIL" && w != "REPEAT") {
      if (isAmberCommand(w)) fail(t.line, w + " cannot be inside REPEAT (amber_script.md, \"Repeating commands\")");
    }
    if (w == "SHADER") return shader(t);
    if (w == "BUFFER") return buffer(t);
    if (w == "IMAGE") return image(t);
    if (w == "SAMPLER") return sampler(t);
    if (w == "STRUCT") return structDecl(t);
    if (w == "PIPELINE" || w == "DERIVE_PIPELINE") return pipeline(t);
    if (w == "CLEAR_COLOR") return clearColor(t, out);
    if (w == "CLEAR_DEPTH") return clearDepth(t, out);
    if (w == "CLEAR") return clear(t, out);
    if (w == "RUN") return run(t, out);
    if (w == "EXPECT") return expect(t, out);
    if (w == "REPEAT") return repeat(t, out);
    if (w == "DEVICE_FEATURE" || w == "DEVICE_EXTENSION" || w == "INSTANCE_EXTENSION") {
      const Token n = word(t, "a name");
      (w == "DEVICE_FEATURE" ? script_.features : script_.extensions).push_back({n.text, t.line});
      return endOfLine(t);
    }
    if (isAmberCommand(w)) unsupported(t.line, w);
    fail(t.line, "unknown command '" + w + "'");
  }

  // ---- SHADER <type> <name> <format> [TARGET_ENV <env>] ... END (amber_script.md, "Shaders")
  void shader(const Token& t) {
    const Token type = word(t, "a shader type");
    const Token name = word(t, "a shader name");
    const Token format = word(t, "a shader format");
    ShaderDecl d;
    d.name = name.text;
    d.line = t.line;
    if (type.text == "vertex") d.stage = ShaderStage::Vertex;
    else if (type.text == "fragment") d.stage = ShaderStage::Fragment;
    else if (type.text == "compute") d.stage = ShaderStage::Compute;
    else if (type.text == "geometry" || type.text == "tessellation_evaluation" || type.text == "tessellation_control" ||
             type.text == "multi" || type.text.starts_with("ray") || type.text == "intersection" ||
             type.text == "any_hit" || type.text == "closest_hit" || type.text == "miss" || type.text == "callable")
      unsupported(type.line, "SHADER " + type.text);
    else fail(type.line, "unknown shader type '" + type.text + "'");
    checkNewName(name, "SHADER");
    if (format.text == "PASSTHROUGH") {
      if (d.stage != ShaderStage::Vertex) fail(format.line, "PASSTHROUGH is a vertex shader only");
      endOfLine(t);
      d.spirv = passthroughVertexShader(file_, t.line);
      script_.shaders.push_back(std::move(d));
      return;
    }
    if (format.text != "GLSL" && format.text != "SPIRV-ASM") {
      if (format.text == "HLSL" || format.text == "SPIRV-HEX" || format.text == "OPENCL-C" || format.text == "SPIRV-BIN")
        unsupported(format.line, "shader format " + format.text);
      fail(format.line, "unknown shader format '" + format.text + "'");
    }
    ShaderSource src;
    src.file = file_;
    src.headerLine = t.line;
    src.firstLine = t.line + 1;
    src.name = d.name;
    src.stage = d.stage;
    while (lex_.onLine(t.line)) {
      const Token k = lex_.next();
      if (k.text == "TARGET_ENV") {
        const Token env = word(k, "an environment");
        if (!knownTargetEnv(env.text)) unsupported(env.line, "TARGET_ENV " + env.text);
        src.targetEnv = env.text;
      } else if (k.text == "VIRTUAL_FILE") {
        unsupported(k.line, "SHADER ... VIRTUAL_FILE");
      } else {
        fail(k.line, "unexpected '" + k.text + "' in the SHADER line");
      }
    }
    int endLine = 0;
    if (!lex_.rawUntilEnd(t.line, src.text, endLine))
      fail(t.line, "SHADER '" + d.name + "' has no END (the file ends at line " + std::to_string(lex_.lineCount()) + ")");
    d.spirv = format.text == "GLSL" ? compileGlsl(src) : assembleSpirv(src);
    script_.shaders.push_back(std::move(d));
  }

  // ---- BUFFER (amber_script.md, "Buffers")
  bool dataType(const Token& t, DataType& out) {
    if (auto it = structs_.find(t.text); it != structs_.end()) {
      out = it->second;
      return true;
    }
    return parseDataType(t.text, out);
  }

  ImageFormat imageFormat(const Token& t) {
    if (t.text == "B8G8R8A8_UNORM") return ImageFormat::B8G8R8A8Unorm;
    if (t.text == "R8G8B8A8_UNORM") return ImageFormat::R8G8B8A8Unorm;
    if (t.text == "R32G32B32A32_SFLOAT") return ImageFormat::R32G32B32A32Sfloat;
    // The stencil of D32_SFLOAT_S8_UINT (amber's default depth format) is unused: no STENCIL.
    if (t.text == "D32_SFLOAT" || t.text == "D32_SFLOAT_S8_UINT") return ImageFormat::D32Sfloat;
    unsupported(t.line, "FORMAT " + t.text);
  }

  void buffer(const Token& t) {
    const Token name = word(t, "a buffer name");
    checkNewName(name, "BUFFER");
    BufferDecl b;
    b.name = name.text;
    b.line = t.line;
    const Token kind = word(t, "DATA_TYPE or FORMAT");
    if (kind.text == "FORMAT") {
      b.format = imageFormat(word(kind, "a format"));
      while (lex_.onLine(t.line)) {
        const Token k = lex_.next();
        unsupported(k.line, "BUFFER ... FORMAT ... " + k.text);
      }
      script_.buffers.push_back(std::move(b));
      return;
    }
    if (kind.text != "DATA_TYPE") fail(kind.line, "BUFFER '" + b.name + "': expected DATA_TYPE or FORMAT, found '" + kind.text + "'");
    const Token type = word(kind, "a data type");
    if (!dataType(type, b.type)) fail(type.line, "unknown data type '" + type.text + "'");
    LayoutRule rule = LayoutRule::Std430;  // amber's default layout for buffers
    Token k = word(type, "DATA, SIZE or a layout");
    if (k.text == "STD140" || k.text == "STD430") {
      rule = k.text == "STD140" ? LayoutRule::Std140 : LayoutRule::Std430;
      k = word(k, "DATA or SIZE");
    }
    b.layout = layoutOf(b.type, rule);
    const size_t perElement = b.layout.components.size();
    if (k.text == "DATA") {
      std::vector<Token> values;
      for (;;) {
        if (lex_.atEnd()) fail(k.line, "BUFFER '" + b.name + "': DATA has no END (the file ends at line " + std::to_string(lex_.lineCount()) + ")");
        Token v = lex_.next();
        if (v.text == "END") break;
        values.push_back(std::move(v));
      }
      if (values.size() % perElement)
        fail(k.line, "BUFFER '" + b.name + "': " + std::to_string(values.size()) + " values are not a whole number of " +
                         b.type.name + " (" + std::to_string(perElement) + " values each)");
      b.elements = values.size() / perElement;
      b.bytes.assign(b.elements * b.layout.stride, std::byte{0});
      for (size_t i = 0; i < values.size(); ++i) {
        const Component& c = b.layout.components[i % perElement];
        if (!writeValue(b.bytes, (i / perElement) * b.layout.stride + c.offset, c.scalar, values[i].text))
          fail(values[i].line, "BUFFER '" + b.name + "': '" + values[i].text + "' is not a " + scalarName(c.scalar) + " value");
      }
    } else if (k.text == "SIZE") {
      const uint32_t n = u32(k, "SIZE (items)");
      if (uint64_t(n) * b.layout.stride > (uint64_t(1) << 30)) fail(k.line, "BUFFER '" + b.name + "': SIZE " + std::to_string(n) + " is over 1 GiB");
      b.elements = n;
      b.bytes.assign(uint64_t(n) * b.layout.stride, std::byte{0});
      const Token init = word(k, "FILL or SERIES_FROM");
      if (init.text == "FILL") {
        const Token v = word(init, "a value");
        for (uint64_t e = 0; e < n; ++e)
          for (const Component& c : b.layout.components)
            if (!writeValue(b.bytes, e * b.layout.stride + c.offset, c.scalar, v.text))
              fail(v.line, "BUFFER '" + b.name + "': FILL '" + v.text + "' is not a " + scalarName(c.scalar) + " value");
      } else if (init.text == "SERIES_FROM") {
        // Each component from <start>, increasing by <inc> per value (float addition for float
        // data, integer addition for integers: amber_script.md, "Buffer Initializers").
        const Token start = word(init, "a start value");
        expectWord(init, "INC_BY");
        const Token inc = word(init, "an increment");
        double ds = 0, di = 0;
        int64_t is = 0, ii = 0;
        const bool fl = isFloat(b.layout.components[0].scalar);
        if (fl ? !(parseDouble(start.text, ds) && parseDouble(inc.text, di)) : !(parseI64(start.text, is) && parseI64(inc.text, ii)))
          fail(start.line, "BUFFER '" + b.name + "': SERIES_FROM needs numbers of the buffer's type");
        uint64_t idx = 0;
        for (uint64_t e = 0; e < n; ++e)
          for (const Component& c : b.layout.components) {
            const std::string v = fl ? std::to_string(ds + di * double(idx)) : std::to_string(is + ii * int64_t(idx));
            ++idx;
            if (!writeValue(b.bytes, e * b.layout.stride + c.offset, c.scalar, v))
              fail(start.line, "BUFFER '" + b.name + "': SERIES_FROM leaves the range of " + scalarName(c.scalar));
          }
      } else {
        fail(init.line, "BUFFER '" + b.name + "': expected FILL or SERIES_FROM, found '" + init.text + "'");
      }
      endOfLine(t);
    } else if (k.text == "WIDTH" || k.text == "HEIGHT" || k.text == "FILE") {
      unsupported(k.line, "BUFFER ... " + k.text);
    } else {
      fail(k.line, "BUFFER '" + b.name + "': expected DATA or SIZE, found '" + k.text + "'");
    }
    if (b.bytes.empty()) fail(t.line, "BUFFER '" + b.name + "' is empty");
    script_.buffers.push_back(std::move(b));
  }

  // ---- IMAGE <name> FORMAT <format> DIM_2D WIDTH <w> HEIGHT <h>
  void image(const Token& t) {
    const Token name = word(t, "an image name");
    checkNewName(name, "IMAGE");
    BufferDecl b;
    b.name = name.text;
    b.line = t.line;
    bool dim2d = false;
    while (lex_.onLine(t.line)) {
      const Token k = lex_.next();
      if (k.text == "FORMAT") b.format = imageFormat(word(k, "a format"));
      else if (k.text == "DIM_2D") dim2d = true;
      else if (k.text == "WIDTH") b.width = u32(k, "WIDTH");
      else if (k.text == "HEIGHT") b.height = u32(k, "HEIGHT");
      else if (k.text == "DIM_1D" || k.text == "DIM_3D" || k.text == "DEPTH" || k.text == "MIP_LEVELS" ||
               k.text == "SAMPLES" || k.text == "DATA_TYPE" || k.text == "FILL" || k.text == "SERIES_FROM" ||
               k.text == "DATA")
        unsupported(k.line, "IMAGE ... " + k.text);
      else fail(k.line, "IMAGE '" + b.name + "': unexpected '" + k.text + "'");
    }
    if (b.format == ImageFormat::None) fail(t.line, "IMAGE '" + b.name + "' has no FORMAT");
    if (!dim2d) unsupported(t.line, "IMAGE without DIM_2D");
    if (!b.width || !b.height || b.width > 16384 || b.height > 16384)
      fail(t.line, "IMAGE '" + b.name + "' needs WIDTH and HEIGHT between 1 and 16384");
    script_.buffers.push_back(std::move(b));
  }

  // ---- SAMPLER <name> [options]. amber's defaults: nearest filters, repeat, LOD 0..1.
  void sampler(const Token& t) {
    const Token name = word(t, "a sampler name");
    checkNewName(name, "SAMPLER");
    SamplerDecl s;
    s.name = name.text;
    s.line = t.line;
    s.desc.maxLod = 1.0f;
    s.desc.name = name.text;
    auto filter = [&](const Token& k) {
      const Token v = word(k, "nearest or linear");
      if (v.text == "nearest") return rhi::Filter::Nearest;
      if (v.text == "linear") return rhi::Filter::Linear;
      fail(v.line, k.text + " takes nearest or linear, not '" + v.text + "'");
    };
    auto address = [&](const Token& k) {
      const Token v = word(k, "an address mode");
      if (v.text == "repeat") return rhi::AddressMode::Repeat;
      if (v.text == "mirrored_repeat") return rhi::AddressMode::MirroredRepeat;
      if (v.text == "clamp_to_edge") return rhi::AddressMode::ClampToEdge;
      if (v.text == "clamp_to_border" || v.text == "mirror_clamp_to_edge") unsupported(v.line, "ADDRESS_MODE " + v.text);
      fail(v.line, "unknown address mode '" + v.text + "'");
    };
    while (lex_.onLine(t.line)) {
      const Token k = lex_.next();
      if (k.text == "MAG_FILTER") s.desc.magFilter = filter(k);
      else if (k.text == "MIN_FILTER") s.desc.minFilter = filter(k);
      else if (k.text == "MIPMAP_MODE") s.desc.mipFilter = filter(k);
      else if (k.text == "ADDRESS_MODE_U") s.desc.addressU = address(k);
      else if (k.text == "ADDRESS_MODE_V") s.desc.addressV = address(k);
      else if (k.text == "ADDRESS_MODE_W") s.desc.addressW = address(k);
      else if (k.text == "MIN_LOD") s.desc.minLod = float(number(k, "MIN_LOD"));
      else if (k.text == "MAX_LOD") s.desc.maxLod = float(number(k, "MAX_LOD"));
      else if (k.text == "NORMALIZED_COORDS") {
      } else if (k.text == "BORDER_COLOR") {
        word(k, "a border colour");  // only used by clamp_to_border, which is skipped
      } else if (k.text == "UNNORMALIZED_COORDS" || k.text == "COMPARE" || k.text == "COMPARE_OP")
        unsupported(k.line, "SAMPLER ... " + k.text);
      else fail(k.line, "SAMPLER '" + s.name + "': unexpected '" + k.text + "'");
    }
    script_.samplers.push_back(std::move(s));
  }

  // ---- STRUCT <name> ... <type> <member> ... END
  void structDecl(const Token& t) {
    const Token name = word(t, "a struct name");
    checkNewName(name, "STRUCT");
    if (lex_.onLine(t.line)) unsupported(lex_.peek().line, "STRUCT ... " + lex_.peek().text);
    DataType s;
    s.name = name.text;
    for (;;) {
      if (lex_.atEnd()) fail(t.line, "STRUCT '" + s.name + "' has no END (the file ends at line " + std::to_string(lex_.lineCount()) + ")");
      const Token m = lex_.next();
      if (m.text == "END") break;
      DataType mt;
      if (!dataType(m, mt)) fail(m.line, "STRUCT '" + s.name + "': unknown member type '" + m.text + "'");
      if (mt.array) unsupported(m.line, "a STRUCT member array");
      const Token mn = word(m, "a member name");
      while (lex_.onLine(m.line)) unsupported(m.line, "STRUCT member ... " + lex_.next().text);
      s.members.push_back({mn.text, std::move(mt)});
    }
    if (s.members.empty()) fail(t.line, "STRUCT '" + s.name + "' has no members");
    structs_[s.name] = std::move(s);
  }

  // ---- PIPELINE / DERIVE_PIPELINE ... END (amber_script.md, "Pipelines")
  void pipeline(const Token& t) {
    PipelineDecl p;
    Token name;
    if (t.text == "PIPELINE") {
      const Token type = word(t, "compute or graphics");
      if (type.text == "compute") p.compute = true;
      else if (type.text != "graphics") {
        if (type.text == "raytracing") unsupported(type.line, "PIPELINE raytracing");
        fail(type.line, "PIPELINE type must be compute or graphics, not '" + type.text + "'");
      }
      name = word(t, "a pipeline name");
    } else {
      name = word(t, "a pipeline name");
      expectWord(t, "FROM");
      const Token parent = word(t, "a parent pipeline");
      // Everything of the parent (shaders, bindings, sizes, DEPTH, VIEWPORT); its attachments
      // are worked out again from the bindings at END (finishPipeline), so a parent's default
      // framebuffer stays the parent's and the derived pipeline gets its own.
      p = script_.pipelines[size_t(pipelineRef(parent))];
    }
    checkNewName(name, "PIPELINE");
    p.name = name.text;
    p.line = t.line;
    endOfLine(t);
    for (;;) {
      if (lex_.atEnd()) fail(t.line, "PIPELINE '" + p.name + "' has no END (the file ends at line " + std::to_string(lex_.lineCount()) + ")");
      const Token k = lex_.next();
      if (k.text == "END") break;
      pipelineEntry(p, k);
    }
    finishPipeline(p, t);
    script_.pipelines.push_back(std::move(p));
  }

  void pipelineEntry(PipelineDecl& p, const Token& k) {
    const std::string& w = k.text;
    if (w == "ATTACH") {
      const Token s = word(k, "a shader name");
      const int i = find(script_.shaders, s.text);
      if (i < 0) fail(s.line, "ATTACH: shader '" + s.text + "' is not declared");
      while (lex_.onLine(k.line)) {
        const Token o = lex_.next();
        if (o.text == "ENTRY_POINT") {
          const Token e = word(o, "an entry point");
          if (e.text != "main") unsupported(e.line, "ENTRY_POINT " + e.text + " (squall's shaders enter at main)");
        } else if (o.text == "TYPE" || o.text == "SPECIALIZE") {
          unsupported(o.line, "ATTACH ... " + o.text);
        } else {
          fail(o.line, "ATTACH: unexpected '" + o.text + "'");
        }
      }
      const ShaderStage st = script_.shaders[size_t(i)].stage;
      if (p.compute != (st == ShaderStage::Compute))
        fail(s.line, "ATTACH: shader '" + s.text + "' is " + (st == ShaderStage::Compute ? "a compute shader in a graphics" : "a graphics shader in a compute") + " pipeline");
      (st == ShaderStage::Vertex ? p.vertex : st == ShaderStage::Fragment ? p.fragment : p.computeShader) = i;
    } else if (w == "FRAMEBUFFER_SIZE") {
      p.width = u32(k, "a width");
      p.height = u32(k, "a height");
      if (!p.width || !p.height || p.width > 16384 || p.height > 16384)
        fail(k.line, "FRAMEBUFFER_SIZE must be between 1 and 16384 on each side");
      endOfLine(k);
    } else if (w == "BIND") {
      bind(p, k);
    } else if (w == "VERTEX_DATA") {
      VertexData v;
      v.line = k.line;
      v.buffer = bufferRef(word(k, "a buffer"), "VERTEX_DATA: buffer");
      if (script_.buffers[size_t(v.buffer)].isImage()) unsupported(k.line, "VERTEX_DATA from a FORMAT buffer");
      expectWord(k, "LOCATION");
      v.location = u32(k, "a location");
      while (lex_.onLine(k.line)) {
        const Token o = lex_.next();
        if (o.text == "RATE") {
          const Token r = word(o, "vertex or instance");
          if (r.text == "instance") v.perInstance = true;
          else if (r.text != "vertex") fail(r.line, "RATE must be vertex or instance, not '" + r.text + "'");
        } else if (o.text == "OFFSET" || o.text == "STRIDE" || o.text == "FORMAT") {
          unsupported(o.line, "VERTEX_DATA ... " + o.text);
        } else {
          fail(o.line, "VERTEX_DATA: unexpected '" + o.text + "'");
        }
      }
      for (const auto& o : p.vertexData)
        if (o.location == v.location) fail(k.line, "VERTEX_DATA: location " + std::to_string(v.location) + " is given twice");
      p.vertexData.push_back(v);
    } else if (w == "INDEX_DATA") {
      p.indexBuffer = bufferRef(word(k, "a buffer"), "INDEX_DATA: buffer");
      const BufferDecl& b = script_.buffers[size_t(p.indexBuffer)];
      if (b.isImage() || b.type.isStruct() || b.type.rows != 1 || b.type.columns != 1 ||
          (b.type.scalar != Scalar::Uint32 && b.type.scalar != Scalar::Uint16 && b.type.scalar != Scalar::Int32))
        unsupported(k.line, "INDEX_DATA of type " + (b.isImage() ? std::string("FORMAT") : b.type.name) + " (squall takes uint16 or uint32 indices)");
      endOfLine(k);
    } else if (w == "DEPTH") {
      endOfLine(k);
      for (;;) {
        if (lex_.atEnd()) fail(k.line, "DEPTH has no END (the file ends at line " + std::to_string(lex_.lineCount()) + ")");
        const Token d = lex_.next();
        if (d.text == "END") break;
        if (d.text == "TEST") p.depthTest = onOff(d);
        else if (d.text == "WRITE") p.depthWrite = onOff(d);
        else if (d.text == "COMPARE_OP") p.depthCompare = compareOp(word(d, "a compare op"));
        else if (d.text == "CLAMP" || d.text == "BOUNDS" || d.text == "BIAS") unsupported(d.line, "DEPTH " + d.text);
        else fail(d.line, "DEPTH: unexpected '" + d.text + "'");
      }
    } else if (w == "VIEWPORT") {
      rhi::Viewport v;
      v.x = float(number(k, "x"));
      v.y = float(number(k, "y"));
      expectWord(k, "SIZE");
      v.width = float(number(k, "a width"));
      v.height = float(number(k, "a height"));
      while (lex_.onLine(k.line)) {
        const Token o = lex_.next();
        if (o.text == "MIN_DEPTH") v.minDepth = float(number(o, "MIN_DEPTH"));
        else if (o.text == "MAX_DEPTH") v.maxDepth = float(number(o, "MAX_DEPTH"));
        else fail(o.line, "VIEWPORT: unexpected '" + o.text + "'");
      }
      if (v.width <= 0 || v.height <= 0) fail(k.line, "VIEWPORT needs a positive SIZE");
      p.viewport = v;
    } else if (w == "SHADER_OPTIMIZATION" || w == "POLYGON_MODE" || w == "CULL_MODE" || w == "FRONT_FACE" ||
               w == "BLEND" || w == "STENCIL" || w == "PATCH_CONTROL_POINTS" || w == "SUBGROUP" ||
               w == "COMPILE_OPTIONS" || w == "PRIMITIVE_RESTART" || w == "LINE_WIDTH" || w == "POLYGON_MODE") {
      unsupported(k.line, "PIPELINE ... " + w);
    } else {
      fail(k.line, "PIPELINE '" + p.name + "': unknown command '" + w + "'");
    }
  }

  rhi::CompareOp compareOp(const Token& t) {
    static const std::pair<const char*, rhi::CompareOp> kOps[] = {
        {"never", rhi::CompareOp::Never},     {"less", rhi::CompareOp::Less},
        {"equal", rhi::CompareOp::Equal},     {"less_or_equal", rhi::CompareOp::LessEqual},
        {"greater", rhi::CompareOp::Greater}, {"not_equal", rhi::CompareOp::NotEqual},
        {"greater_or_equal", rhi::CompareOp::GreaterEqual}, {"always", rhi::CompareOp::Always}};
    for (const auto& [n, op] : kOps)
      if (t.text == n) return op;
    fail(t.line, "unknown compare op '" + t.text + "'");
  }

  void bind(PipelineDecl& p, const Token& k) {
    const Token what = word(k, "BUFFER or SAMPLER");
    if (what.text == "SAMPLER" || what.text == "BUFFER_ARRAY" || what.text == "SAMPLER_ARRAY")
      unsupported(what.line, "BIND " + what.text + " (squall binds combined image samplers)");
    if (what.text != "BUFFER") fail(what.line, "BIND takes BUFFER or SAMPLER, not '" + what.text + "'");
    Binding b;
    b.line = k.line;
    b.buffer = bufferRef(word(k, "a buffer name"), "BIND: buffer");
    expectWord(k, "AS");
    const Token kind = word(k, "a buffer type");
    const BufferDecl& buf = script_.buffers[size_t(b.buffer)];
    if (kind.text == "color") b.kind = BindKind::Color;
    else if (kind.text == "depth_stencil") b.kind = BindKind::Depth;
    else if (kind.text == "uniform") b.kind = BindKind::Uniform;
    else if (kind.text == "storage") b.kind = BindKind::Storage;
    else if (kind.text == "combined_image_sampler") b.kind = BindKind::CombinedImageSampler;
    else if (kind.text == "push_constant" || kind.text == "uniform_dynamic" || kind.text == "storage_dynamic" ||
             kind.text == "sampled_image" || kind.text == "storage_image" || kind.text == "uniform_texel_buffer" ||
             kind.text == "storage_texel_buffer" || kind.text == "resolve")
      unsupported(kind.line, "BIND BUFFER ... AS " + kind.text);
    else fail(kind.line, "unknown buffer type '" + kind.text + "'");
    bool hasSet = false, hasBinding = false;
    while (lex_.onLine(k.line)) {
      const Token o = lex_.next();
      if (o.text == "LOCATION") b.location = u32(o, "a location");
      else if (o.text == "DESCRIPTOR_SET") b.set = u32(o, "a descriptor set"), hasSet = true;
      else if (o.text == "BINDING") b.binding = u32(o, "a binding"), hasBinding = true;
      else if (o.text == "SAMPLER") {
        const Token s = word(o, "a sampler name");
        b.sampler = find(script_.samplers, s.text);
        if (b.sampler < 0) fail(s.line, "BIND: sampler '" + s.text + "' is not declared");
      } else if (o.text == "BASE_MIP_LEVEL" || o.text == "DESCRIPTOR_OFFSET" || o.text == "DESCRIPTOR_RANGE" || o.text == "FORMAT")
        unsupported(o.line, "BIND BUFFER ... " + o.text);
      else fail(o.line, "BIND: unexpected '" + o.text + "'");
    }
    const bool attachment = b.kind == BindKind::Color || b.kind == BindKind::Depth;
    if (attachment || b.kind == BindKind::CombinedImageSampler) {
      if (!buf.isImage()) fail(k.line, "BIND: buffer '" + buf.name + "' is not a FORMAT buffer or IMAGE (needed AS " + kind.text + ")");
    } else if (buf.isImage()) {
      unsupported(k.line, "a FORMAT buffer bound AS " + kind.text);
    }
    if (p.compute && attachment) fail(k.line, "BIND ... AS " + kind.text + " in a compute pipeline");
    if (!attachment && !hasBinding) fail(k.line, "BIND BUFFER ... AS " + kind.text + " needs BINDING");
    (void)hasSet;  // DESCRIPTOR_SET defaults to 0
    if (b.kind == BindKind::CombinedImageSampler && b.sampler < 0) fail(k.line, "BIND ... AS combined_image_sampler needs SAMPLER");
    if (b.kind == BindKind::Depth && script_.buffers[size_t(b.buffer)].format != ImageFormat::D32Sfloat)
      fail(k.line, "BIND: buffer '" + buf.name + "' AS depth_stencil is not of a depth format");
    if (b.kind == BindKind::Color && script_.buffers[size_t(b.buffer)].format == ImageFormat::D32Sfloat)
      fail(k.line, "BIND: buffer '" + buf.name + "' AS color is of a depth format");
    // A new binding of the same slot replaces the old one (DERIVE_PIPELINE overrides).
    auto same = [&](const Binding& o) {
      if (b.kind == BindKind::Color) return o.kind == BindKind::Color && o.location == b.location;
      if (b.kind == BindKind::Depth) return o.kind == BindKind::Depth;
      return !(o.kind == BindKind::Color || o.kind == BindKind::Depth) && o.set == b.set && o.binding == b.binding;
    };
    p.bindings.erase(std::remove_if(p.bindings.begin(), p.bindings.end(), same), p.bindings.end());
    p.bindings.push_back(b);
  }

  void finishPipeline(PipelineDecl& p, const Token& t) {
    if (p.compute) {
      if (p.computeShader < 0) fail(t.line, "compute PIPELINE '" + p.name + "' has no compute shader ATTACHed");
      return;
    }
    if (p.vertex < 0 || p.fragment < 0)
      fail(t.line, "graphics PIPELINE '" + p.name + "' needs a vertex and a fragment shader ATTACHed (amber_script.md, \"Shader Type\")");
    p.colors.clear();
    p.depth = -1;
    for (const auto& b : p.bindings) {
      if (b.kind == BindKind::Color) {
        if (b.location >= 8) fail(b.line, "BIND ... AS color: LOCATION " + std::to_string(b.location) + " is beyond 7");
        if (p.colors.size() <= b.location) p.colors.resize(b.location + 1, -1);
        p.colors[b.location] = b.buffer;
      } else if (b.kind == BindKind::Depth) {
        p.depth = b.buffer;
      }
    }
    for (size_t i = 0; i < p.colors.size(); ++i)
      if (p.colors[i] < 0) unsupported(t.line, "a colour attachment gap (no LOCATION " + std::to_string(i) + ")");
    if (p.colors.empty()) {
      // amber_script.md, "Pipeline Buffers": no colour attachment -> one B8G8R8A8_UNORM.
      BufferDecl fb;
      fb.name = p.name + ".framebuffer";
      fb.line = t.line;
      fb.format = ImageFormat::B8G8R8A8Unorm;
      script_.buffers.push_back(std::move(fb));
      p.colors.push_back(int(script_.buffers.size()) - 1);
    }
    std::vector<int> attachments = p.colors;
    if (p.depth >= 0) attachments.push_back(p.depth);
    for (const int a : attachments) {
      BufferDecl& b = script_.buffers[size_t(a)];
      if (b.width == 0) {
        b.width = p.width;
        b.height = p.height;
      } else if (b.width != p.width || b.height != p.height) {
        fail(t.line, "PIPELINE '" + p.name + "': attachment '" + b.name + "' is " + std::to_string(b.width) + "x" +
                         std::to_string(b.height) + ", but FRAMEBUFFER_SIZE is " + std::to_string(p.width) + "x" +
                         std::to_string(p.height));
      }
    }
  }

  // ---- commands
  const PipelineDecl& graphicsPipeline(const Token& t, int& index) {
    index = pipelineRef(t);
    const PipelineDecl& p = script_.pipelines[size_t(index)];
    if (p.compute) fail(t.line, "pipeline '" + p.name + "' is a compute pipeline");
    return p;
  }

  void clearColor(const Token& t, std::vector<Command>& out) {
    Command c;
    c.kind = Command::SetClearColor;
    c.line = t.line;
    graphicsPipeline(word(t, "a pipeline"), c.pipeline);
    for (int i = 0; i < 4; ++i) {
      const Token v = word(t, "r g b a (0-255)");
      uint64_t n = 0;
      if (!parseU64(v.text, n) || n > 255) fail(v.line, "CLEAR_COLOR values are integers 0-255, not '" + v.text + "'");
      c.rgba[size_t(i)] = double(n);
    }
    endOfLine(t);
    out.push_back(std::move(c));
  }
  void clearDepth(const Token& t, std::vector<Command>& out) {
    Command c;
    c.kind = Command::SetClearDepth;
    c.line = t.line;
    graphicsPipeline(word(t, "a pipeline"), c.pipeline);
    c.depth = float(number(t, "a depth"));
    endOfLine(t);
    out.push_back(std::move(c));
  }
  void clear(const Token& t, std::vector<Command>& out) {
    Command c;
    c.kind = Command::Clear;
    c.line = t.line;
    graphicsPipeline(word(t, "a pipeline"), c.pipeline);
    endOfLine(t);
    out.push_back(std::move(c));
  }

  Topology topology(const Token& t) {
    std::string s = t.text;
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
    if (s == "point_list") return Topology::PointList;
    if (s == "line_list") return Topology::LineList;
    if (s == "line_strip") return Topology::LineStrip;
    if (s == "triangle_list") return Topology::TriangleList;
    if (s == "triangle_strip") return Topology::TriangleStrip;
    if (s == "triangle_fan") return Topology::TriangleFan;
    if (s.ends_with("_with_adjacency") || s == "patch_list") unsupported(t.line, "topology " + t.text);
    fail(t.line, "unknown topology '" + t.text + "'");
  }

  void run(const Token& t, std::vector<Command>& out) {
    Command c;
    c.line = t.line;
    const Token pn = word(t, "a pipeline");
    c.pipeline = pipelineRef(pn);
    const PipelineDecl& p = script_.pipelines[size_t(c.pipeline)];
    const Token k = word(t, "workgroup counts or a draw");
    if (p.compute) {
      uint64_t x = 0;
      if (!parseU64(k.text, x) || x > 0xffffffffu) fail(k.line, "RUN of compute pipeline '" + p.name + "' takes x y z workgroup counts, not '" + k.text + "'");
      c.kind = Command::Compute;
      c.groups[0] = uint32_t(x);
      c.groups[1] = u32(t, "y");
      c.groups[2] = u32(t, "z");
      endOfLine(t);
      out.push_back(std::move(c));
      return;
    }
    if (k.text == "DRAW_RECT" || k.text == "DRAW_GRID") {
      c.kind = k.text == "DRAW_RECT" ? Command::DrawRect : Command::DrawGrid;
      expectWord(t, "POS");
      c.x = float(number(t, "x"));
      c.y = float(number(t, "y"));
      expectWord(t, "SIZE");
      c.w = float(number(t, "a width"));
      c.h = float(number(t, "a height"));
      if (c.kind == Command::DrawGrid) {
        expectWord(t, "CELLS");
        c.columns = u32(t, "columns");
        c.rows = u32(t, "rows");
        if (!c.columns || !c.rows || uint64_t(c.columns) * c.rows > 1u << 20)
          fail(t.line, "DRAW_GRID needs between 1 and 2^20 CELLS");
      }
      endOfLine(t);
      out.push_back(std::move(c));
      return;
    }
    if (k.text != "DRAW_ARRAY") {
      if (k.text == "TIMED_EXECUTION") unsupported(k.line, "RUN ... TIMED_EXECUTION");
      fail(k.line, "RUN of graphics pipeline '" + p.name + "': expected DRAW_RECT, DRAW_GRID or DRAW_ARRAY, found '" + k.text + "'");
    }
    c.kind = Command::DrawArray;
    bool hasTopology = false;
    while (lex_.onLine(t.line)) {
      const Token o = lex_.next();
      if (o.text == "INDEXED") c.indexed = true;
      else if (o.text == "AS") c.topology = topology(word(o, "a topology")), hasTopology = true;
      else if (o.text == "START_IDX") c.start = u32(o, "START_IDX");
      else if (o.text == "COUNT") c.count = u32(o, "COUNT");
      else if (o.text == "INSTANCE_COUNT") c.instances = u32(o, "INSTANCE_COUNT");
      else if (o.text == "START_INSTANCE") {
        if (u32(o, "START_INSTANCE") != 0) unsupported(o.line, "a non-zero START_INSTANCE");
      } else fail(o.line, "DRAW_ARRAY: unexpected '" + o.text + "'");
    }
    if (!hasTopology) fail(t.line, "DRAW_ARRAY needs AS <topology>");
    if (c.indexed && p.indexBuffer < 0) fail(t.line, "DRAW_ARRAY INDEXED: pipeline '" + p.name + "' has no INDEX_DATA");
    if (p.vertexData.empty() && !c.count) fail(t.line, "DRAW_ARRAY without VERTEX_DATA needs a COUNT");
    out.push_back(std::move(c));
  }

  bool comparator(const std::string& s, Compare& c) {
    static const std::pair<const char*, Compare> kOps[] = {{"EQ", Compare::Eq}, {"NE", Compare::Ne}, {"LT", Compare::Lt},
                                                            {"LE", Compare::Le}, {"GT", Compare::Gt}, {"GE", Compare::Ge}};
    for (const auto& [n, v] : kOps)
      if (s == n) {
        c = v;
        return true;
      }
    return false;
  }

  void tolerances(const Token& t, Command& c) {
    // TOLERANCE <value>[%]{1,4} (amber_script.md, "Expectations")
    while (lex_.onLine(t.line) && c.tolerances.size() < 4) {
      std::string s = lex_.peek().text;
      Tolerance tol;
      if (s.ends_with("%")) {
        tol.percent = true;
        s.pop_back();
      }
      if (!parseDouble(s, tol.value)) break;
      lex_.next();
      if (tol.value < 0) fail(t.line, "TOLERANCE must not be negative");
      c.tolerances.push_back(tol);
    }
    if (c.tolerances.empty()) fail(t.line, "TOLERANCE needs 1 to 4 values");
  }

  void expect(const Token& t, std::vector<Command>& out) {
    Command c;
    c.line = t.line;
    const std::string_view lt = lex_.lineText(t.line);
    c.text = std::string(lt.substr(lt.find_first_not_of(" \t")));
    if (const auto hash = c.text.find(" #"); hash != std::string::npos) c.text.resize(hash);
    const Token bn = word(t, "a buffer");
    c.buffer = bufferRef(bn, "EXPECT: buffer");
    const BufferDecl& b = script_.buffers[size_t(c.buffer)];
    const Token k = word(t, "IDX or a comparison");
    if (k.text == "EQ_BUFFER" || k.text == "RMSE_BUFFER" || k.text == "EQ_HISTOGRAM_EMD_BUFFER") {
      c.kind = k.text == "EQ_BUFFER" ? Command::ExpectEqBuffer : k.text == "RMSE_BUFFER" ? Command::ExpectRmse : Command::ExpectEmd;
      c.other = bufferRef(word(t, "a buffer"), "EXPECT: buffer");
      const BufferDecl& o = script_.buffers[size_t(c.other)];
      if (b.isImage() != o.isImage() || (b.isImage() ? b.format != o.format : b.type.name != o.type.name))
        fail(t.line, "EXPECT " + k.text + ": '" + b.name + "' and '" + o.name + "' differ in type or format");
      // amber's EMD compares 8-bit, four-channel images only (buffer.cc, CompareHistogramEMD).
      if (c.kind == Command::ExpectEmd && (!b.isImage() || b.format == ImageFormat::D32Sfloat || b.format == ImageFormat::R32G32B32A32Sfloat))
        fail(t.line, "EXPECT EQ_HISTOGRAM_EMD_BUFFER compares 8-bit four-channel images, and '" + b.name + "' is not one");
      if (c.kind != Command::ExpectEqBuffer) {
        expectWord(t, "TOLERANCE");
        tolerances(t, c);
      }
      endOfLine(t);
      out.push_back(std::move(c));
      return;
    }
    if (k.text != "IDX") fail(k.line, "EXPECT: expected IDX, EQ_BUFFER or RMSE_BUFFER after the buffer, found '" + k.text + "'");
    const Token first = word(k, "an index");
    const bool imageProbe = b.isImage() && lex_.onLine(t.line) && isNumber(lex_.peek().text);
    if (imageProbe) {
      c.kind = Command::ExpectImage;
      uint64_t v = 0;
      if (!parseU64(first.text, v) || v > 0xffffffffu) fail(first.line, "EXPECT: IDX x must be an unsigned integer, not '" + first.text + "'");
      c.px = uint32_t(v);
      c.py = u32(t, "y");
      c.pw = c.ph = 1;
      if (lex_.onLine(t.line) && lex_.peek().text == "SIZE") {
        lex_.next();
        c.pw = u32(t, "a width");
        c.ph = u32(t, "a height");
      }
      Token cmp = word(t, "EQ_RGBA or EQ_RGB");
      if (cmp.text == "TOLERANCE") {
        tolerances(t, c);
        cmp = word(t, "EQ_RGBA or EQ_RGB");
      }
      if (cmp.text != "EQ_RGBA" && cmp.text != "EQ_RGB") fail(cmp.line, "EXPECT on an image: expected EQ_RGBA or EQ_RGB, found '" + cmp.text + "'");
      c.hasAlpha = cmp.text == "EQ_RGBA";
      for (int i = 0; i < (c.hasAlpha ? 4 : 3); ++i) c.rgba[size_t(i)] = number(t, "a channel value");
      endOfLine(t);
      if (uint64_t(c.px) + c.pw > b.width || uint64_t(c.py) + c.ph > b.height)
        if (b.width) fail(t.line, "EXPECT: the rectangle " + std::to_string(c.px) + "," + std::to_string(c.py) + " size " +
                              std::to_string(c.pw) + "x" + std::to_string(c.ph) + " is outside image '" + b.name + "' (" +
                              std::to_string(b.width) + "x" + std::to_string(b.height) + ")");
      out.push_back(std::move(c));
      return;
    }
    c.kind = Command::ExpectBuffer;
    uint64_t offset = 0;
    if (!parseU64(first.text, offset)) fail(first.line, "EXPECT: IDX must be a byte offset, not '" + first.text + "'");
    c.offset = offset;
    Token cmp = word(t, "a comparison");
    if (cmp.text == "TOLERANCE") {
      tolerances(t, c);
      cmp = word(t, "a comparison");
    }
    if (!comparator(cmp.text, c.compare)) {
      if (cmp.text == "EQ_RGBA" || cmp.text == "EQ_RGB") fail(cmp.line, "EXPECT " + cmp.text + " needs IDX x y on an image");
      fail(cmp.line, "EXPECT: unknown comparison '" + cmp.text + "'");
    }
    if (!c.tolerances.empty() && c.compare != Compare::Eq) fail(cmp.line, "EXPECT: TOLERANCE goes with EQ only");
    while (lex_.onLine(t.line)) c.values.push_back(lex_.next().text);
    if (c.values.empty()) fail(t.line, "EXPECT: no values to compare");
    checkBufferExpect(c, b);
    out.push_back(std::move(c));
  }

  // The values of a buffer EXPECT, from byte IDX on, are the buffer's components in order
  // (padding skipped); each must parse as its component's type and lie inside the buffer.
  void checkBufferExpect(const Command& c, const BufferDecl& b) {
    if (b.isImage()) {
      if (b.format != ImageFormat::D32Sfloat && b.format != ImageFormat::R32G32B32A32Sfloat)
        unsupported(c.line, "a buffer EXPECT on an 8-bit image (use EQ_RGBA)");
      if (c.offset % 4) fail(c.line, "EXPECT: IDX " + std::to_string(c.offset) + " is not at a value of '" + b.name + "'");
      const uint64_t size = uint64_t(b.width) * b.height * (b.format == ImageFormat::D32Sfloat ? 4 : 16);
      if (b.width && c.offset + 4 * c.values.size() > size)
        fail(c.line, "EXPECT: " + std::to_string(c.values.size()) + " values from byte " + std::to_string(c.offset) +
                         " reach past the end of '" + b.name + "' (" + std::to_string(size) + " bytes)");
      std::vector<std::byte> scratch(8);
      for (const auto& v : c.values)
        if (!writeValue(scratch, 0, Scalar::Float, v)) fail(c.line, "EXPECT: '" + v + "' is not a float value");
      return;
    }
    const Layout& l = b.layout;
    const uint64_t element = c.offset / l.stride, within = c.offset % l.stride;
    size_t comp = l.components.size();
    for (size_t i = 0; i < l.components.size(); ++i)
      if (l.components[i].offset == within) comp = i;
    if (comp == l.components.size())
      fail(c.line, "EXPECT: IDX " + std::to_string(c.offset) + " is not the offset of a value in '" + b.name + "' (" +
                       b.type.name + ", " + std::to_string(l.stride) + " bytes per element)");
    const uint64_t lastIndex = element * l.components.size() + comp + c.values.size();
    if (lastIndex > b.elements * l.components.size())
      fail(c.line, "EXPECT: " + std::to_string(c.values.size()) + " values from byte " + std::to_string(c.offset) +
                       " reach past the end of '" + b.name + "' (" + std::to_string(b.elements) + " x " + b.type.name +
                       ", " + std::to_string(b.bytes.size()) + " bytes)");
    std::vector<std::byte> scratch(8);
    for (size_t i = 0; i < c.values.size(); ++i) {
      const Scalar s = l.components[(comp + i) % l.components.size()].scalar;
      if (!writeValue(scratch, 0, s, c.values[i])) fail(c.line, "EXPECT: '" + c.values[i] + "' is not a " + scalarName(s) + " value");
    }
  }

  void repeat(const Token& t, std::vector<Command>& out) {
    const uint32_t n = u32(t, "a count");
    endOfLine(t);
    std::vector<Command> body;
    for (;;) {
      if (lex_.atEnd()) fail(t.line, "REPEAT has no END (the file ends at line " + std::to_string(lex_.lineCount()) + ")");
      if (lex_.peek().text == "END") {
        lex_.next();
        break;
      }
      topLevel(body, true);
    }
    if (uint64_t(n) * body.size() > 100000) fail(t.line, "REPEAT " + std::to_string(n) + " unrolls to more than 100000 commands");
    for (uint32_t i = 0; i < n; ++i) out.insert(out.end(), body.begin(), body.end());
  }

  Lexer lex_;
  std::string file_;
  Script script_;
  std::map<std::string, DataType> structs_;
};

}  // namespace

const char* toString(Status s) {
  switch (s) {
    case Status::Passed: return "passed";
    case Status::Failed: return "failed";
    case Status::Skipped: return "skipped";
  }
  return "?";
}

std::shared_ptr<const Script> parseText(std::string_view text, const std::string& fileName) {
  return std::make_shared<const Script>(Parser(text, fileName).parse());
}

std::shared_ptr<const Script> parseFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parseText(ss.str(), path);
}

const std::string& fileName(const Script& script) { return script.file; }
const std::string& parseSkipReason(const Script& script) { return script.skip; }

}  // namespace squall::amber
