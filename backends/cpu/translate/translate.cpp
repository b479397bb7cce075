// The SPIR-V -> C++ translator of the CPU backend (the library behind squall_cpu_translate and
// the run-time compile path).
//
// Translates one validated SPIR-V module to C++ for the CPU backend, at build time or at run time, with
// SPIRV-Cross's C++ backend (CompilerCPP) — subclassed here, because its own resource emission
// does not fit a Vulkan-1.2 module: it drops every storage buffer (it only looks for blocks in
// the Uniform storage class), refers to push constants by a name it never declares, ignores
// Offset/ArrayStride/MatrixStride (std140 comes out wrong) and emits the same C linkage symbols
// for every shader (they cannot be linked together). This subclass keeps SPIRV-Cross's
// expression and control-flow emission (emit_function) and replaces the rest:
//
//   * each shader becomes one struct, `Shader`, in a namespace named by the module's hash,
//     derived from the runtime's invocation base of its stage (built-in variables as members);
//   * blocks are structs with the module's explicit layout (padding, strided arrays and
//     matrices, runtime arrays), bound by reference from the runtime's binding table;
//   * shared variables live in a per-workgroup `Shared` struct, private globals per invocation;
//   * a module description (name, SPIR-V hash, stage, workgroup size, whether it uses barrier())
//     registers the native code with the runtime, so the backend finds it from the SPIR-V alone.
//
// A construct the runtime does not execute fails the build here, naming the shader and the
// construct (see unsupported()).
#include "translate.h"

#include "lanes.h"

#include <spirv_cross/spirv_cpp.hpp>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

using namespace spirv_cross;
using namespace spv;

namespace squall::cpu::translate {

TranslateError::TranslateError(std::string shaderName, std::string what)
    : std::runtime_error(what.rfind("shader '", 0) == 0 ? what : "shader '" + shaderName + "': " + what),
      shader(std::move(shaderName)) {}

UnsupportedConstruct::UnsupportedConstruct(const std::string& shaderName, std::string what)
    : TranslateError(shaderName, "shader '" + shaderName + "': " + what + " is not supported by the CPU backend"),
      construct(std::move(what)) {}

namespace {

thread_local const std::string* g_shaderName = nullptr;  // the module being translated (this thread)

[[noreturn]] void unsupported(const std::string& what) { throw UnsupportedConstruct(*g_shaderName, what); }

uint64_t fnv1a(const std::vector<uint32_t>& words) {
  uint64_t h = 1469598103934665603ull;
  for (uint32_t w : words)
    for (int i = 0; i < 4; ++i) {
      h ^= (w >> (8 * i)) & 0xffu;
      h *= 1099511628211ull;
    }
  return h;
}

bool usesOp(const std::vector<uint32_t>& words, uint32_t op) {
  for (size_t i = 5; i < words.size();) {
    const uint32_t count = words[i] >> 16;
    if ((words[i] & 0xffffu) == op) return true;
    if (count == 0) break;
    i += count;
  }
  return false;
}

class SquallCpp : public CompilerCPP {
 public:
  SquallCpp(std::vector<uint32_t> words, uint64_t hash) : CompilerCPP(words), words_(std::move(words)), hash_(hash) {}

  std::string compile() override {
    options.es = false;
    options.version = 450;
    backend.float_literal_suffix = true;
    backend.double_literal_suffix = false;
    backend.long_long_literal_suffix = true;
    backend.uint32_t_literal_suffix = true;
    backend.basic_int_type = "int32_t";
    backend.basic_uint_type = "uint32_t";
    backend.swizzle_is_function = true;
    backend.shared_is_implied = true;
    backend.unsized_array_supported = false;
    backend.explicit_struct_type = true;
    backend.use_initializer_list = true;
    backend.discard_literal = "throw ::squall::cpu::Discard{}";

    fixup_type_alias();
    reorder_type_alias();
    build_function_control_flow_graphs_and_analyze();
    update_active_builtins();
    checkSubset();
    // glslang names functions by their mangled signature ("putf(f1;"); keep the GLSL name
    // (add_function_overload disambiguates overloads).
    ir.for_each_typed_id<SPIRFunction>([&](uint32_t id, SPIRFunction&) {
      const std::string n = get_name(id);
      if (const auto p = n.find('('); p != std::string::npos) set_name(id, n.substr(0, p));
    });

    uint32_t pass = 0;
    do {
      if (pass >= 3) throw TranslateError(*g_shaderName, "SPIRV-Cross recompiled 3 times");
      reset(pass);
      buffer.reset();
      inits_.clear();
      emitted_structs_.clear();
      inputs_.clear();
      outputs_.clear();
      emit_header();
      emitResources();
      emit_function(get<SPIRFunction>(ir.default_entry_point), Bitset());
      end_scope_decl();  // struct Shader
      emitModule();
      end_scope();  // namespace
      ++pass;
    } while (is_forcing_recompilation());
    return buffer.str();
  }

 private:
  // -- what the runtime executes --------------------------------------------------------------
  void checkSubset() {
    const auto model = get_execution_model();
    if (model != ExecutionModelGLCompute && model != ExecutionModelVertex && model != ExecutionModelFragment &&
        model != ExecutionModelGeometry)
      unsupported("this execution model");
    ir.for_each_typed_id<SPIRType>([&](uint32_t, const SPIRType& t) {
      if (t.basetype == SPIRType::Double || t.basetype == SPIRType::Int64 || t.basetype == SPIRType::UInt64)
        unsupported("64-bit types");
      if (t.basetype == SPIRType::Half || t.basetype == SPIRType::Short || t.basetype == SPIRType::UShort ||
          t.basetype == SPIRType::SByte || t.basetype == SPIRType::UByte)
        unsupported("8/16-bit types");
    });
    ir.for_each_typed_id<SPIRVariable>([&](uint32_t, const SPIRVariable& v) {
      if (v.storage == StorageClassPhysicalStorageBuffer) unsupported("buffer device addresses");
    });
  }

  // -- header: the runtime, and one namespace per module --------------------------------------
  void emit_header() override {
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash_));
    statement("// Generated by squall_cpu_translate from '", *g_shaderName, "' (SPIRV-Cross C++ backend); do not edit.");
    statement("#include <squall/cpu/shader.h>");
    if (!lanes_) lanes_ = std::make_unique<LaneCode>(emitLanes(words_));
    if (!lanes_->code.empty()) statement("#include <squall/cpu/lanes.h>");
    statement("");
    statement("namespace squall::cpu::generated::shader_", hex);
    begin_scope();
    statement("using namespace ::squall::cpu::glsl;");
    statement("");
  }

  const char* invocationBase() const {
    switch (get_execution_model()) {
      case ExecutionModelGLCompute: return "::squall::cpu::ComputeInvocation";
      case ExecutionModelVertex: return "::squall::cpu::VertexInvocation";
      case ExecutionModelFragment: return "::squall::cpu::FragmentInvocation";
      case ExecutionModelGeometry: return "::squall::cpu::GeometryInvocation";
      default: unsupported("this execution model");
    }
  }

  // -- types with the module's explicit layout ------------------------------------------------
  bool isBlock(const SPIRType& t) const {
    return has_decoration(t.self, DecorationBlock) || has_decoration(t.self, DecorationBufferBlock);
  }

  // The C++ type of member `index` of struct `s` (laid out as declared).
  std::string memberType(const SPIRType& s, uint32_t index, bool& runtimeArray) {
    runtimeArray = false;
    const SPIRType& m = get<SPIRType>(s.member_types[index]);
    const bool explicitLayout = has_member_decoration(s.self, index, DecorationOffset);
    SPIRType elem = m;
    elem.array.clear();
    elem.array_size_literal.clear();
    std::string base;
    if (elem.columns > 1 && explicitLayout) {
      if (has_member_decoration(s.self, index, DecorationRowMajor)) unsupported("row-major matrices");
      const uint32_t stride = type_struct_member_matrix_stride(s, index);
      base = stride == elem.vecsize * 4 ? type_to_glsl(elem)
                                        : "::squall::cpu::StridedMat<" + std::to_string(elem.columns) + ", " +
                                              std::to_string(elem.vecsize) + ", " + std::to_string(stride) + ">";
    } else {
      base = type_to_glsl(elem);
    }
    if (m.array.empty()) return base;
    if (m.array.size() > 1) unsupported("arrays of arrays in structs");
    if (!explicitLayout) return "std::array<" + base + ", " + to_array_size(m, 0) + ">";
    const uint32_t stride = type_struct_member_array_stride(s, index);
    if (m.array[0] == 0 && m.array_size_literal[0]) {
      runtimeArray = true;
      return "::squall::cpu::RuntimeArray<" + base + ", " + std::to_string(stride) + ">";
    }
    return "::squall::cpu::Strided<" + base + ", " + to_array_size(m, 0) + ", " + std::to_string(stride) + ">";
  }

  void emitStruct(SPIRType& type) {
    const uint32_t self = type.self;
    for (uint32_t id : emitted_structs_)
      if (id == self) return;
    // Members first: structs of structs.
    for (uint32_t mt : type.member_types) {
      auto& m = get<SPIRType>(mt);
      if (m.basetype == SPIRType::Struct) emitStruct(get<SPIRType>(m.self));
    }
    emitted_structs_.push_back(self);
    auto& t = get<SPIRType>(self);
    t.type_alias = 0;
    const std::string name = to_name(self);
    statement("struct ", name);
    begin_scope();
    uint32_t at = 0;
    bool explicitLayout = false;
    std::vector<std::string> asserts;
    for (uint32_t i = 0; i < t.member_types.size(); ++i) {
      bool runtimeArray = false;
      const std::string mtype = memberType(t, i, runtimeArray);
      const std::string mname = to_member_name(t, i);
      if (has_member_decoration(self, i, DecorationOffset)) {
        explicitLayout = true;
        const uint32_t offset = type_struct_member_offset(t, i);
        if (offset < at) unsupported("overlapping block members");
        if (offset > at) statement("std::byte _pad", i, "[", offset - at, "];");
        at = offset + (runtimeArray ? 0 : uint32_t(get_declared_struct_member_size(t, i)));
        asserts.push_back("static_assert(offsetof(" + name + ", " + mname + ") == " + std::to_string(offset) +
                          ", \"layout of " + name + "::" + mname + "\");");
      }
      statement(mtype, " ", mname, ";");
    }
    if (t.member_types.empty()) statement("uint32_t _empty;");
    end_scope_decl();
    if (explicitLayout)
      for (auto& a : asserts) statement(a);
    statement("");
  }

  // -- resources ------------------------------------------------------------------------------
  std::string storageImageType(const SPIRType& t) { return type_to_glsl(t); }

  void emitResources() {
    // Plain structs (function-local and nested types) at namespace scope.
    ir.for_each_typed_id<SPIRType>([&](uint32_t, SPIRType& t) {
      if (t.basetype == SPIRType::Struct && t.array.empty() && !t.pointer && !isBlock(t) && t.type_alias == 0)
        emitStruct(t);
    });

    statement("struct Shader final : ", invocationBase());
    begin_scope();
    statement("using Base = ", invocationBase(), ";");

    // Blocks: uniform and storage buffers (by reference), push constants.
    bool anyShared = false;
    std::vector<uint32_t> privates, shared;
    ir.for_each_typed_id<SPIRVariable>([&](uint32_t id, SPIRVariable& var) {
      auto& type = get<SPIRType>(var.basetype);
      if (var.storage == StorageClassFunction || !type.pointer) return;
      if (is_hidden_variable(var) && var.storage != StorageClassWorkgroup && var.storage != StorageClassPrivate) return;
      const std::string name = to_name(id);
      const uint32_t set = get_decoration(id, DecorationDescriptorSet), binding = get_decoration(id, DecorationBinding);
      if ((var.storage == StorageClassUniform || var.storage == StorageClassStorageBuffer) && isBlock(type)) {
        if (!type.array.empty()) unsupported("arrays of buffer blocks");
        add_resource_name(id);
        emitStruct(get<SPIRType>(type.self));
        const std::string block = to_name(type.self);
        statement(block, "& ", name, ";");
        inits_.push_back(name + "(b.buffer<" + block + ">(" + std::to_string(set) + ", " + std::to_string(binding) +
                         "))");
      } else if (var.storage == StorageClassPushConstant) {
        add_resource_name(id);
        emitStruct(get<SPIRType>(type.self));
        const std::string block = to_name(type.self);
        statement(block, "& ", name, ";");
        inits_.push_back(name + "(b.push<" + block + ">())");
      } else if (var.storage == StorageClassUniformConstant) {
        if (!type.array.empty()) unsupported("arrays of textures or images");
        if (type.basetype != SPIRType::SampledImage && type.basetype != SPIRType::Image)
          unsupported("this uniform constant (separate samplers, atomic counters)");
        add_resource_name(id);
        const std::string ctype = type_to_glsl(type);
        statement(ctype, " ", name, ";");
        inits_.push_back(name + "(b.texture<" + ctype + ">(" + std::to_string(set) + ", " + std::to_string(binding) +
                         "))");
      } else if (var.storage == StorageClassWorkgroup) {
        anyShared = true;
        shared.push_back(id);
      } else if (var.storage == StorageClassPrivate) {
        privates.push_back(id);
      } else if ((var.storage == StorageClassInput || var.storage == StorageClassOutput) &&
                 interface_variable_exists_in_entry_point(id) && !is_builtin_variable(var)) {
        add_resource_name(id);
        if (isBlock(type)) unsupported("interface blocks (user in/out blocks)");
        const bool in = var.storage == StorageClassInput;
        const uint32_t location = get_decoration(id, DecorationLocation);
        statement(variable_decl(type, name, id), "{};");
        (in ? inputs_ : outputs_).push_back({location, name, type.array.empty() ? 1u : type.array[0]});
      }
    });

    // Shared memory: one Shared per workgroup, referenced by every invocation.
    statement("struct Shared");
    begin_scope();
    for (uint32_t id : shared) {
      add_resource_name(id);
      auto& var = get<SPIRVariable>(id);
      statement(variable_decl(get<SPIRType>(var.basetype), to_name(id), id), ";");
    }
    if (!anyShared) statement("uint32_t _none;");
    end_scope_decl();
    for (uint32_t id : shared) {
      auto& var = get<SPIRVariable>(id);
      const std::string name = to_name(id);
      auto& type = get<SPIRType>(var.basetype);
      SPIRType plain = type;
      statement(variable_decl(plain, "", id), "& ", name, ";");
      inits_.push_back(name + "(static_cast<Shared*>(shared)->" + name + ")");
    }

    // Constant arrays indexed at run time (look-up tables): once per shader.
    ir.for_each_typed_id<SPIRConstant>([&](uint32_t id, SPIRConstant& c) {
      if (c.specialization) unsupported("specialization constants");
      if (!c.is_used_as_lut) return;
      add_resource_name(id);
      statement("static inline const ", variable_decl(get<SPIRType>(c.constant_type), to_name(id), id), " = ",
                constant_expression(c), ";");
    });

    // Private globals: one per invocation.
    for (uint32_t id : privates) {
      add_resource_name(id);
      auto& var = get<SPIRVariable>(id);
      std::string init = var.initializer ? " = " + to_expression(var.initializer) : "{}";
      statement(variable_decl(get<SPIRType>(var.basetype), to_name(id), id), init, ";");
    }
    if (get_execution_model() == ExecutionModelGLCompute) {
      const auto& wg = get_entry_point().workgroup_size;
      statement("static constexpr uint32_t kWorkgroupSize[3] = {", wg.x, "u, ", wg.y, "u, ", wg.z, "u};");
    }
    statement("");
    std::string ctor = "explicit Shader(const ::squall::cpu::Bindings& b, void* shared)";
    if (!inits_.empty()) {
      ctor += " : ";
      for (size_t i = 0; i < inits_.size(); ++i) ctor += (i ? ", " : "") + inits_[i];
    }
    statement(ctor);
    begin_scope();
    statement("(void)b;");
    statement("(void)shared;");
    end_scope();
    statement("");
  }

  void emitModule() {
    statement("");
    for (auto* list : {&inputs_, &outputs_}) {
      const bool in = list == &inputs_;
      statement("static void* ", in ? "input" : "output", "(void* s, uint32_t location)");
      begin_scope();
      statement("Shader& sh = *static_cast<Shader*>(s);");
      statement("(void)sh;");
      statement("switch (location)");
      begin_scope();
      for (auto& io : *list)
        for (uint32_t k = 0; k < io.locations; ++k)
          statement("case ", io.location + k, ": return &sh.", io.name, io.locations > 1 ? "[" + std::to_string(k) + "]" : "", ";");
      statement("default: return nullptr;");
      end_scope();
      end_scope();
    }
    uint32_t wg[3] = {1, 1, 1};
    if (get_execution_model() == ExecutionModelGLCompute) {
      const auto& w = get_entry_point().workgroup_size;
      wg[0] = w.x;
      wg[1] = w.y;
      wg[2] = w.z;
    }
    const bool barrier = usesOp(words_, OpControlBarrier);
    const bool derivatives = usesOp(words_, OpDPdx) || usesOp(words_, OpDPdy) || usesOp(words_, OpFwidth) ||
                             usesOp(words_, OpImageSampleImplicitLod) || usesOp(words_, OpImageSampleDrefImplicitLod) ||
                             usesOp(words_, OpDPdxFine) || usesOp(words_, OpDPdyFine) ||
                             usesOp(words_, OpDPdxCoarse) || usesOp(words_, OpDPdyCoarse) ||
                             usesOp(words_, OpFwidthFine) || usesOp(words_, OpFwidthCoarse);
    char hex[32];
    std::snprintf(hex, sizeof hex, "0x%016llxull", static_cast<unsigned long long>(hash_));
    // The lane-wide variant (lanes.cpp), or why the module has none.
    if (!lanes_) lanes_ = std::make_unique<LaneCode>(emitLanes(words_));
    std::string laneArgs = "nullptr, nullptr";
    if (!lanes_->code.empty()) {
      std::istringstream code(lanes_->code);
      for (std::string l; std::getline(code, l);) statement(l);
      laneArgs = "&kLanes, nullptr";
    } else {
      std::string reason;
      for (char c : lanes_->scalarReason) reason += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
      laneArgs = "nullptr, \"" + reason + "\"";
    }
    statement("const ::squall::cpu::ShaderModule kModule = ::squall::cpu::withLanes(::squall::cpu::describe<Shader>(\"",
              *g_shaderName, "\", ", hex, ", ", words_.size(), "u, ", wg[0], "u, ", wg[1], "u, ", wg[2],
              "u, sizeof(Shader::Shared), ", barrier ? "true" : "false", ", ", derivatives ? "true" : "false",
              ", &input, &output), ", laneArgs, ");");
    statement("const ::squall::cpu::Registration kRegistration(kModule);");
  }

  // -- functions: members of Shader -----------------------------------------------------------
  void emit_function_prototype(SPIRFunction& func, const Bitset&) override {
    // `discard` (OpKill) returns from a fragment shader's main, flagging the invocation, and
    // throws from the functions main calls (see Discard in shader.h). SPIRV-Cross emits each
    // function's prototype right before its body, so the literal applies to that body.
    backend.discard_literal = func.self == ir.default_entry_point && get_execution_model() == ExecutionModelFragment
                                  ? "{ gl_SquallDiscarded = true; return; }"
                                  : "throw ::squall::cpu::Discard{}";
    if (func.self != ir.default_entry_point) add_function_overload(func);
    local_variable_names = resource_names;
    std::string decl = "inline " + type_to_glsl(get<SPIRType>(func.return_type)) + " ";
    if (func.self == ir.default_entry_point) {
      decl += "main";
      processing_entry_point = true;
    } else {
      decl += to_name(func.self);
    }
    decl += "(";
    for (auto& arg : func.arguments) {
      add_local_variable_name(arg.id);
      decl += argumentDecl(arg);
      if (&arg != &func.arguments.back()) decl += ", ";
      if (auto* var = maybe_get<SPIRVariable>(arg.id)) var->parameter = &arg;
    }
    statement(decl + ")");
  }

  std::string argumentDecl(const SPIRFunction::Parameter& arg) {
    auto& type = expression_type(arg.id);
    const bool constref = !type.pointer || arg.write_count == 0;
    auto& var = get<SPIRVariable>(arg.id);
    std::string base = type_to_glsl(type);
    const std::string name = to_name(var.self);
    for (uint32_t i = 0; i < type.array.size(); i++) base = "std::array<" + base + ", " + to_array_size(type, i) + ">";
    return (constref ? "const " : "") + base + " &" + name;
  }

  // A constant array stored whole: SPIRV-Cross writes `x = { a, b, c };`, which initializes a
  // std::array only by brace elision, and brace elision does not apply when the elements are
  // themselves braced (an array of structs: gfz-struct-array-index's `struct_array = { { 1, 1,
  // 1 }, ... };` did not compile). One more pair of braces is the std::array's own aggregate
  // (C++20 [dcl.init.aggr]); the rest as SPIRV-Cross stores.
  void emit_store_statement(uint32_t lhs, uint32_t rhs) override {
    // A helper invocation's stores have no effect (Vulkan spec, "Helper Invocations": "Stores
    // and atomics performed by helper invocations must not have any effect on memory"): in a
    // fragment shader a store to a storage buffer is guarded by gl_HelperInvocation (atomics
    // and imageStore check it in the runtime, shader.h / images.h).
    if (get_execution_model() == ExecutionModelFragment &&
        get_expression_effective_storage_class(lhs) == StorageClassStorageBuffer) {
      statement("if (!gl_HelperInvocation)");
      begin_scope();
      storeStatement(lhs, rhs);
      end_scope();
      return;
    }
    storeStatement(lhs, rhs);
  }
  void storeStatement(uint32_t lhs, uint32_t rhs) {
    const auto* c = maybe_get<SPIRConstant>(rhs);
    if (c && !get<SPIRType>(c->constant_type).array.empty()) {
      statement(to_dereferenced_expression(lhs), " = { ", to_expression(rhs), " };");
      register_write(lhs);  // as the base does: expressions that read lhs are stale now
      return;
    }
    CompilerCPP::emit_store_statement(lhs, rhs);
  }

  std::string variable_decl(const SPIRType& type, const std::string& name, uint32_t) override {
    std::string base = type_to_glsl(type);
    for (uint32_t i = 0; i < type.array.size(); i++) {
      if (!type.array[i] && type.array_size_literal[i]) unsupported("runtime arrays outside buffer blocks");
      base = "std::array<" + base + ", " + to_array_size(type, i) + ">";
    }
    return name.empty() ? base : base + " " + name;
  }

  struct Interface {
    uint32_t location;
    std::string name;
    uint32_t locations;
  };

  std::vector<uint32_t> words_;
  uint64_t hash_;
  std::vector<std::string> inits_;
  std::vector<uint32_t> emitted_structs_;
  std::vector<Interface> inputs_, outputs_;
  std::unique_ptr<LaneCode> lanes_;
};

}  // namespace

uint64_t moduleHash(const std::vector<uint32_t>& words) { return fnv1a(words); }

std::string translateModule(const std::vector<uint32_t>& words, const std::string& shaderName) {
  struct Scope {
    const std::string* saved;
    explicit Scope(const std::string* n) : saved(g_shaderName) { g_shaderName = n; }
    ~Scope() { g_shaderName = saved; }
  } scope(&shaderName);
  if (words.size() < 5 || words[0] != 0x07230203u) throw TranslateError(shaderName, "not a SPIR-V module");
  try {
    SquallCpp compiler(words, fnv1a(words));
    return compiler.compile();
  } catch (const TranslateError&) {
    throw;
  } catch (const std::exception& e) {
    // SPIRV-Cross's own errors (CompilerError): name the shader.
    throw TranslateError(shaderName, e.what());
  }
}

}  // namespace squall::cpu::translate
