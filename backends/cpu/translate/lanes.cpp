// The lane emitter: a compute or fragment module as C++ that runs N invocations (8 or 16) at once
// (a fragment batch: N / 4 2x2 quads, lanes 4q..4q+3 quad q's pixels; raster/rasterization.cpp
// LaneQuads fills it and writes its samples), written
// straight from SPIR-V's structured control flow (not through SPIRV-Cross, whose emission forwards
// expressions as strings and writes branches as C++ control flow where lanes need masks).
//
// 1. Normalise (SPIRV-Tools' optimizer): inline every call into the entry point, then rewrite
//    function variables to SSA (OpPhi), so that the emitter sees one function of SSA values.
// 2. Uniformity, a forward data flow over ids to a fixed point: an id is varying when an operand
//    is; roots are the per-invocation built-ins (gl_GlobalInvocationID, gl_LocalInvocationID,
//    gl_LocalInvocationIndex) and storage-buffer and storage-image reads (another invocation may
//    have written them); constants, push constants, uniform-buffer loads at uniform addresses,
//    gl_WorkGroupID / gl_NumWorkGroups and image sizes are uniform. A branch on a varying
//    condition is divergent; a loop whose construct holds a divergent branch is divergent; an
//    OpPhi is varying when an incoming value is, or when its block joins divergent paths (the
//    merge of a divergent selection, the continue target and merge of a divergent loop); an id
//    defined in a divergent loop and used outside it is varying (lanes leave in different
//    iterations) and is assigned under the mask, so that a lane keeps its last iteration's value.
// 3. Emission: uniform ids are scalars (float, int32_t, uint32_t, bool), computed once per batch;
//    varying ids lane vectors (lanes.h). Vectors and matrices are flattened to components.
//    A selection on a uniform condition stays a C++ `if`; on a varying one, each arm runs under
//    its lane mask (skipped when empty), phis at the merge are blends under the edge's mask.
//    A uniform loop is a C++ loop; a divergent one keeps a mask of the lanes still in it
//    (cleared by break and return; `continue` masks lanes for the rest of the iteration) and
//    runs while any lane is in it. Side effects (stores, image writes) and resource reads run
//    lane by lane over the mask's lanes, through the scalar runtime's own functions, so that each
//    lane computes the scalar translation's bits.
//
// Fragment shaders: every input is varying (lanes.h FragmentBatch: gl_FragCoord, gl_FrontFacing,
// gl_HelperInvocation, location inputs); outputs and gl_FragDepth are stored under the mask;
// derivatives are shuffles within each quad (Ops::dfdx/dfdy, the scalar quadExchange's
// differences), texture()'s implicit level comes from them through the runtime's gradientLod;
// discard clears the lanes from `alive` and sets them in B.discarded; storage stores skip helper
// lanes (the scalar translation's gl_HelperInvocation guard).
//
// Anything else (barrier(), atomics, shared memory, vertex and geometry stages, switch, function
// variables left after SSA, unhandled opcodes ...) gives no lane code: the module runs scalar
// only, never half, and the reason is recorded in the module (ShaderModule::scalarReason).
#include "lanes.h"

#include <spirv_cross/GLSL.std.450.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <map>
#include <set>
#include <spirv-tools/optimizer.hpp>
#include <spirv_cross/spirv.hpp>
#include <sstream>
#include <unordered_map>

namespace squall::cpu::translate {
namespace {

using namespace spv;

struct Unhandled {
  std::string why;
};
[[noreturn]] void no(const std::string& why) { throw Unhandled{why}; }

enum class Kind : uint8_t { None, F, I, U, B };

struct Type {
  Op op = OpNop;
  uint32_t elem = 0;   // vector/matrix/array element, pointer pointee, sampled image's image
  uint32_t count = 0;  // vector size, matrix columns, array length (the constant's value)
  uint32_t width = 0;
  bool isSigned = false;
  std::vector<uint32_t> members;
  StorageClass storage = StorageClassMax;
  Dim dim = DimMax;
  uint32_t depth = 0, arrayed = 0, ms = 0, sampled = 0;
};

struct Inst {
  Op op = OpNop;
  std::vector<uint32_t> w;  // operands (the words after the opcode word)
};

struct Block {
  uint32_t label = 0;
  std::vector<Inst> phis, body;
  Inst merge, term;
};

// A pointer: a global variable and the access chain's indices into it.
struct Ptr {
  uint32_t root = 0;
  std::vector<uint32_t> indices;
};

struct Value {
  Kind kind = Kind::None;
  uint32_t comps = 0;
  uint32_t type = 0;
  uint32_t block = 0;  // the defining block (0: global)
};

std::string hexId(uint32_t id) { return std::to_string(id); }

// The opcodes a refusal names most often, by name (the rest by number).
std::string opName(Op op) {
  switch (op) {
    case OpVectorTimesMatrix:
      return "OpVectorTimesMatrix (matrix products)";
    case OpMatrixTimesVector:
      return "OpMatrixTimesVector (matrix products)";
    case OpMatrixTimesMatrix:
      return "OpMatrixTimesMatrix (matrix products)";
    case OpMatrixTimesScalar:
      return "OpMatrixTimesScalar (matrix products)";
    case OpOuterProduct:
      return "OpOuterProduct";
    case OpTranspose:
      return "OpTranspose";
    case OpVectorExtractDynamic:
      return "OpVectorExtractDynamic (a vector indexed at run time)";
    case OpVectorInsertDynamic:
      return "OpVectorInsertDynamic (a vector indexed at run time)";
    case OpImageSampleImplicitLod:
      return "OpImageSampleImplicitLod (texture() with derivatives)";
    case OpImageGather:
      return "OpImageGather (textureGather)";
    case OpImageQueryLod:
      return "OpImageQueryLod";
    case OpImageQueryLevels:
      return "OpImageQueryLevels";
    case OpFunctionCall:
      return "OpFunctionCall (a call the optimizer did not inline)";
    case OpCopyMemory:
      return "OpCopyMemory";
    case OpFRem:
      return "OpFRem";
    case OpSMod:
      return "OpSMod";
    case OpQuantizeToF16:
      return "OpQuantizeToF16";
    case OpIsNan:
      return "OpIsNan";
    case OpIsInf:
      return "OpIsInf";
    default:
      return "opcode " + std::to_string(op);
  }
}

class Emitter {
 public:
  explicit Emitter(const std::vector<uint32_t>& words) { parse(words); }

  std::string run() {
    if (model_ != ExecutionModelGLCompute && model_ != ExecutionModelFragment)
      no("the lane path covers compute and fragment shaders (this module's stage runs scalar)");
    fragment_ = model_ == ExecutionModelFragment;
    analyseCfg();
    uniformity();
    return emit();
  }

 private:
  // -- parsing ------------------------------------------------------------------------------
  void parse(const std::vector<uint32_t>& words) {
    bound_ = words[3];
    Block* cur = nullptr;
    int functions = 0;
    for (size_t i = 5; i < words.size();) {
      const uint32_t count = words[i] >> 16;
      const Op op = Op(words[i] & 0xffffu);
      if (count == 0 || i + count > words.size()) no("a malformed module");
      Inst in{op, std::vector<uint32_t>(words.begin() + i + 1, words.begin() + i + count)};
      i += count;
      switch (op) {
        case OpCapability: {
          const Capability c = Capability(in.w[0]);
          if (c != CapabilityShader && c != CapabilityImageQuery && c != CapabilitySampled1D &&
              c != CapabilityDerivativeControl &&
              c != CapabilityStorageImageWriteWithoutFormat && c != CapabilityStorageImageReadWithoutFormat)
            no("capability " + std::to_string(c));
          break;
        }
        case OpExtInstImport: {
          const char* name = reinterpret_cast<const char*>(&in.w[1]);
          if (std::strcmp(name, "GLSL.std.450") == 0)
            glsl_ = in.w[0];
          else if (std::strncmp(name, "NonSemantic.", 12) != 0)
            no(std::string("extended instruction set ") + name);
          break;
        }
        case OpEntryPoint:
          if (entry_) no("several entry points");
          model_ = ExecutionModel(in.w[0]);
          entry_ = in.w[1];
          break;
        case OpDecorate: {
          decor_[in.w[0]][Decoration(in.w[1])] = in.w.size() > 2 ? in.w[2] : 1;
          break;
        }
        case OpMemberDecorate:
          memberDecor_[{in.w[0], in.w[1]}][Decoration(in.w[2])] = in.w.size() > 3 ? in.w[3] : 1;
          break;
        case OpTypeVoid:
        case OpTypeBool:
        case OpTypeInt:
        case OpTypeFloat:
        case OpTypeVector:
        case OpTypeMatrix:
        case OpTypeArray:
        case OpTypeRuntimeArray:
        case OpTypeStruct:
        case OpTypePointer:
        case OpTypeImage:
        case OpTypeSampledImage:
        case OpTypeFunction:
        case OpTypeSampler: {
          Type t;
          t.op = op;
          const uint32_t id = in.w[0];
          if (op == OpTypeInt) {
            t.width = in.w[1];
            t.isSigned = in.w[2] != 0;
          }
          if (op == OpTypeFloat) t.width = in.w[1];
          if ((op == OpTypeInt || op == OpTypeFloat) && t.width != 32) no("non-32-bit types");
          if (op == OpTypeVector || op == OpTypeMatrix) {
            t.elem = in.w[1];
            t.count = in.w[2];
          }
          if (op == OpTypeArray) {
            t.elem = in.w[1];
            t.count = constScalar(in.w[2]);
          }
          if (op == OpTypeRuntimeArray) t.elem = in.w[1];
          if (op == OpTypeStruct) t.members.assign(in.w.begin() + 1, in.w.end());
          if (op == OpTypePointer) {
            t.storage = StorageClass(in.w[1]);
            t.elem = in.w[2];
          }
          if (op == OpTypeImage) {
            t.elem = in.w[1];
            t.dim = Dim(in.w[2]);
            t.depth = in.w[3];
            t.arrayed = in.w[4];
            t.ms = in.w[5];
            t.sampled = in.w[6];
          }
          if (op == OpTypeSampledImage) t.elem = in.w[1];
          types_[id] = t;
          break;
        }
        case OpConstant: {
          const Type& t = types_.at(in.w[0]);
          consts_[in.w[1]] = {in.w[2]};
          constType_[in.w[1]] = in.w[0];
          (void)t;
          break;
        }
        case OpConstantTrue:
        case OpConstantFalse:
          consts_[in.w[1]] = {op == OpConstantTrue ? 1u : 0u};
          constType_[in.w[1]] = in.w[0];
          break;
        case OpConstantComposite: {
          std::vector<uint32_t> v;
          for (size_t k = 2; k < in.w.size(); ++k) {
            auto it = consts_.find(in.w[k]);
            if (it == consts_.end()) no("a constant array or struct");
            v.insert(v.end(), it->second.begin(), it->second.end());
          }
          consts_[in.w[1]] = v;
          constType_[in.w[1]] = in.w[0];
          break;
        }
        case OpConstantNull:
        case OpUndef: {
          if (cur && op == OpUndef) {  // in a function: still a constant zero
          }
          const uint32_t n = flatCount(in.w[0]);
          if (n == 0) no("a null or undefined composite");
          consts_[in.w[1]] = std::vector<uint32_t>(n, 0u);
          constType_[in.w[1]] = in.w[0];
          break;
        }
        case OpSpecConstant:
        case OpSpecConstantTrue:
        case OpSpecConstantFalse:
        case OpSpecConstantComposite:
        case OpSpecConstantOp:
          no("specialization constants");
        case OpVariable: {
          const StorageClass sc = StorageClass(in.w[2]);
          if (cur) {
            // left after SSA (an array or a vector indexed at run time, a variable the rewrite
            // kept): lane storage of its own (emitLocalLoad / emitLocalStore)
            locals_[in.w[1]] = Local{types_.at(in.w[0]).elem, in.w.size() > 3 ? in.w[3] : 0u};
          } else {
            globals_[in.w[1]] = {in.w[0], sc};
          }
          break;
        }
        case OpFunction:
          ++functions;
          if (functions > 1) no("function calls the optimizer did not inline");
          break;
        case OpFunctionEnd:
          cur = nullptr;
          break;
        case OpFunctionParameter:
          no("function parameters");
        case OpLabel:
          blocks_.push_back(Block{});
          cur = &blocks_.back();
          cur->label = in.w[0];
          break;
        case OpExecutionMode:
        case OpExecutionModeId:
        case OpSource:
        case OpSourceExtension:
        case OpName:
        case OpMemberName:
        case OpString:
        case OpLine:
        case OpNoLine:
        case OpModuleProcessed:
        case OpMemoryModel:
        case OpExtension:
        case OpSourceContinued:
        case OpDecorationGroup:
        case OpDecorateString:
        case OpMemberDecorateString:
          break;
        case OpSelectionMerge:
        case OpLoopMerge:
          if (!cur) no("a merge outside a function");
          cur->merge = in;
          break;
        case OpBranch:
        case OpBranchConditional:
        case OpSwitch:
        case OpReturn:
        case OpReturnValue:
        case OpKill:
        case OpUnreachable:
        case OpTerminateInvocation:
          if (!cur) no("a terminator outside a function");
          cur->term = in;
          break;
        case OpPhi:
          cur->phis.push_back(in);
          break;
        default:
          if (!cur) no("opcode " + std::to_string(op) + " at module scope");
          cur->body.push_back(in);
      }
    }
    if (!entry_) no("no entry point");
    for (auto& b : blocks_) blockIndex_[b.label] = &b - blocks_.data();
  }

  uint32_t constScalar(uint32_t id) const {
    auto it = consts_.find(id);
    if (it == consts_.end() || it->second.size() != 1) no("a non-constant array length or index");
    return it->second[0];
  }

  // Components of a value type (vectors and matrices flattened); 0 for anything else.
  uint32_t flatCount(uint32_t typeId) const {
    const Type& t = types_.at(typeId);
    switch (t.op) {
      case OpTypeBool:
      case OpTypeInt:
      case OpTypeFloat:
        return 1;
      case OpTypeVector:
        return t.count;
      case OpTypeMatrix:
        return t.count * flatCount(t.elem);
      default:
        return 0;
    }
  }
  Kind kindOf(uint32_t typeId) const {
    const Type& t = types_.at(typeId);
    switch (t.op) {
      case OpTypeBool:
        return Kind::B;
      case OpTypeInt:
        return t.isSigned ? Kind::I : Kind::U;
      case OpTypeFloat:
        return Kind::F;
      case OpTypeVector:
      case OpTypeMatrix:
        return kindOf(t.elem);
      default:
        return Kind::None;
    }
  }
  bool has(uint32_t id, Decoration d) const {
    auto it = decor_.find(id);
    return it != decor_.end() && it->second.count(d);
  }
  uint32_t dec(uint32_t id, Decoration d) const {
    auto it = decor_.find(id);
    if (it == decor_.end() || !it->second.count(d)) return 0;
    return it->second.at(d);
  }
  bool hasMember(uint32_t id, uint32_t m, Decoration d) const {
    auto it = memberDecor_.find({id, m});
    return it != memberDecor_.end() && it->second.count(d);
  }
  uint32_t memberDec(uint32_t id, uint32_t m, Decoration d) const {
    auto it = memberDecor_.find({id, m});
    if (it == memberDecor_.end() || !it->second.count(d)) return 0;
    return it->second.at(d);
  }

  // -- control flow: successors, dominators, loop constructs -------------------------------
  std::vector<uint32_t> succ(const Block& b) const {
    const Inst& t = b.term;
    if (t.op == OpBranch) return {t.w[0]};
    if (t.op == OpBranchConditional) return {t.w[1], t.w[2]};
    if (t.op == OpSwitch) return {t.w[1]};
    return {};
  }
  size_t idx(uint32_t label) const {
    auto it = blockIndex_.find(label);
    if (it == blockIndex_.end()) no("a branch to an unknown block");
    return it->second;
  }

  void analyseCfg() {
    const size_t n = blocks_.size();
    for (auto& b : blocks_) {
      // The one switch handled: a default-only switch, a breakable one-trip construct (what
      // SPIRV-Tools' merge-return makes of early returns); any other switch runs scalar.
      if (b.term.op == OpSwitch && (b.term.w.size() != 2 || b.merge.op != OpSelectionMerge)) no("switch (OpSwitch)");
      if ((b.term.op == OpKill || b.term.op == OpTerminateInvocation) && model_ != ExecutionModelFragment)
        no("discard outside a fragment shader");
      if (b.term.op == OpReturnValue) no("a return value");
      if (b.term.op == OpNop) no("a block without a terminator");
    }
    preds_.assign(n, {});
    for (size_t i = 0; i < n; ++i)
      for (uint32_t s : succ(blocks_[i])) preds_[idx(s)].push_back(i);
    // Reverse post order, then Cooper, Harvey & Kennedy's iterative dominators ("A Simple, Fast
    // Dominance Algorithm", 2001).
    std::vector<int> order;
    std::vector<bool> seen(n, false);
    std::function<void(size_t)> dfs = [&](size_t i) {
      seen[i] = true;
      for (uint32_t s : succ(blocks_[i]))
        if (!seen[idx(s)]) dfs(idx(s));
      order.push_back(int(i));
    };
    dfs(0);
    std::reverse(order.begin(), order.end());
    std::vector<int> rpo(n, -1);
    for (size_t k = 0; k < order.size(); ++k) rpo[order[k]] = int(k);
    idom_.assign(n, -1);
    idom_[0] = 0;
    for (bool changed = true; changed;) {
      changed = false;
      for (size_t k = 1; k < order.size(); ++k) {
        const int b = order[k];
        int nd = -1;
        for (size_t p : preds_[b]) {
          if (idom_[p] < 0) continue;
          if (nd < 0) {
            nd = int(p);
            continue;
          }
          int x = int(p), y = nd;
          while (x != y) {
            while (rpo[x] > rpo[y]) x = idom_[x];
            while (rpo[y] > rpo[x]) y = idom_[y];
          }
          nd = x;
        }
        if (nd >= 0 && idom_[b] != nd) {
          idom_[b] = nd;
          changed = true;
        }
      }
    }
    reachable_ = seen;
    // Loop constructs: the blocks the header dominates that its merge does not (SPIR-V 2.11).
    for (size_t h = 0; h < n; ++h) {
      if (blocks_[h].merge.op != OpLoopMerge && blocks_[h].term.op != OpSwitch) continue;
      const size_t m = idx(blocks_[h].merge.w[0]);
      if (blocks_[h].merge.op == OpLoopMerge && blocks_[h].merge.w[1] == blocks_[h].label)
        no("a loop whose header is its continue target");
      std::vector<bool> in(n, false);
      for (size_t b = 0; b < n; ++b)
        if (reachable_[b] && dominates(h, b) && !(reachable_[m] && dominates(m, b))) in[b] = true;
      construct_[h] = in;
    }
  }
  bool dominates(size_t a, size_t b) const {
    for (;;) {
      if (a == b) return true;
      if (b == 0 || idom_[b] < 0) return false;
      b = size_t(idom_[b]);
    }
  }

  // -- uniformity -------------------------------------------------------------------------
  bool isValueOperand(uint32_t id) const { return values_.count(id) != 0; }
  bool var(uint32_t id) const { return varying_.count(id) != 0; }

  // The ids an instruction reads (result type and result id excluded), for the usual shapes.
  std::vector<uint32_t> operands(const Inst& in) const {
    std::vector<uint32_t> out;
    switch (in.op) {
      case OpExtInst:
        out.assign(in.w.begin() + 4, in.w.end());
        break;
      case OpStore:
        out = {in.w[0], in.w[1]};
        break;
      case OpImageWrite:
        out.assign(in.w.begin(), in.w.end());
        break;
      case OpCompositeExtract:
        out = {in.w[2]};
        break;
      case OpCompositeInsert:
        out = {in.w[2], in.w[3]};
        break;
      case OpVectorShuffle:
        out = {in.w[2], in.w[3]};
        break;
      default:
        if (in.w.size() > 2) out.assign(in.w.begin() + 2, in.w.end());
    }
    return out;
  }
  static bool hasResult(Op op) {
    switch (op) {
      case OpStore:
      case OpImageWrite:
      case OpNop:
      case OpLine:
      case OpNoLine:
      case OpControlBarrier:
      case OpMemoryBarrier:
        return false;
      default:
        return true;
    }
  }

  BuiltIn builtinOf(uint32_t var) const {
    return has(var, DecorationBuiltIn) ? BuiltIn(dec(var, DecorationBuiltIn)) : BuiltInMax;
  }
  StorageClass storageOf(uint32_t ptr) const {
    auto it = ptrs_.find(ptr);
    if (it == ptrs_.end()) return StorageClassMax;
    if (locals_.count(it->second.root)) return StorageClassFunction;
    return globals_.at(it->second.root).second;
  }
  bool isBufferBlock(uint32_t root) const {
    const Type& pt = types_.at(globals_.at(root).first);
    return has(pt.elem, DecorationBufferBlock);
  }

  void uniformity() {
    // Values and pointers first (one pass: SSA, dominators before uses but for phis).
    for (auto& g : globals_) ptrs_[g.first] = Ptr{g.first, {}};
    for (auto& [id, l] : locals_) {
      ptrs_[id] = Ptr{id, {}};
      slotCount(l.type);  // refuses what lane storage does not hold
    }
    for (auto& b : blocks_) {
      for (auto& in : b.phis) values_[in.w[1]] = {kindOf(in.w[0]), flatCount(in.w[0]), in.w[0], b.label};
      for (auto& in : b.body) {
        if (in.op == OpAccessChain || in.op == OpInBoundsAccessChain) {
          auto it = ptrs_.find(in.w[2]);
          if (it == ptrs_.end())
            no("an access chain on a pointer that is not a variable's");
          Ptr p = it->second;
          p.indices.insert(p.indices.end(), in.w.begin() + 3, in.w.end());
          ptrs_[in.w[1]] = p;
          continue;
        }
        if (!hasResult(in.op) || in.w.size() < 2) continue;
        if (in.op == OpLoad && types_.at(in.w[0]).op != OpTypePointer) {
          const uint32_t n = flatCount(in.w[0]);
          if (n == 0) {
            const Op top = types_.at(in.w[0]).op;
            if (top == OpTypeSampledImage || top == OpTypeImage) {
              auto it = ptrs_.find(in.w[2]);
              if (it == ptrs_.end() || !it->second.indices.empty()) no("an array of textures or images");
              resources_[in.w[1]] = it->second.root;
              continue;
            }
            no("a load of a struct or array value");
          }
        }
        if (in.op == OpImage || in.op == OpSampledImage) {
          if (in.op == OpSampledImage) no("separate samplers (OpSampledImage)");
          auto it = resources_.find(in.w[2]);
          if (it == resources_.end()) no("an image of an unknown resource");
          resources_[in.w[1]] = it->second;
          continue;
        }
        const uint32_t n = flatCount(in.w[0]);
        if (n == 0) no("opcode " + std::to_string(in.op) + " with a non-value result");
        values_[in.w[1]] = {kindOf(in.w[0]), n, in.w[0], b.label};
      }
    }
    // Constant tables: initialised function variables never stored to (glslang's `indexable`
    // for a constant array indexed at run time).
    for (auto& [id, l] : locals_) l.table = l.init != 0;
    for (auto& b : blocks_)
      for (auto& in : b.body)
        if (in.op == OpStore && ptrs_.count(in.w[0]) && locals_.count(ptrs_.at(in.w[0]).root))
          locals_.at(ptrs_.at(in.w[0]).root).table = false;
    // Uses (the block each id is read in; a phi reads its value at the end of the predecessor).
    std::unordered_map<uint32_t, std::vector<size_t>> uses;
    for (size_t bi = 0; bi < blocks_.size(); ++bi) {
      auto& b = blocks_[bi];
      for (auto& in : b.phis)
        for (size_t k = 2; k + 1 < in.w.size(); k += 2) uses[in.w[k]].push_back(idx(in.w[k + 1]));
      for (auto& in : b.body)
        for (uint32_t o : operands(in)) uses[o].push_back(bi);
      if (b.term.op == OpBranchConditional) uses[b.term.w[0]].push_back(bi);
    }

    for (bool changed = true; changed;) {
      changed = false;
      auto mark = [&](uint32_t id) {
        if (!varying_.count(id)) {
          varying_.insert(id);
          changed = true;
        }
      };
      // Divergent branches, loops and joins from what is varying so far.
      std::set<size_t> joins;
      divergentLoops_.clear();
      for (auto& [h, in] : construct_) {
        for (size_t b = 0; b < blocks_.size(); ++b)
          if (in[b] && blocks_[b].term.op == OpBranchConditional && var(blocks_[b].term.w[0])) {
            divergentLoops_.insert(h);
            break;
          }
      }
      for (size_t b = 0; b < blocks_.size(); ++b) {
        const Block& blk = blocks_[b];
        if (blk.merge.op == OpSelectionMerge && blk.term.op == OpBranchConditional && var(blk.term.w[0]))
          joins.insert(idx(blk.merge.w[0]));
        if (blk.merge.op == OpLoopMerge && divergentLoops_.count(b)) {
          joins.insert(idx(blk.merge.w[0]));
          joins.insert(idx(blk.merge.w[1]));
        }
        if (blk.term.op == OpSwitch && divergentLoops_.count(b)) joins.insert(idx(blk.merge.w[0]));
      }
      for (size_t bi = 0; bi < blocks_.size(); ++bi) {
        const Block& b = blocks_[bi];
        for (auto& in : b.phis) {
          bool v = joins.count(bi) != 0;
          for (size_t k = 2; k + 1 < in.w.size(); k += 2) v = v || var(in.w[k]);
          if (v) mark(in.w[1]);
        }
        for (auto& in : b.body) {
          if (in.op == OpAccessChain || in.op == OpInBoundsAccessChain) {
            bool v = var(in.w[2]);
            for (size_t k = 3; k < in.w.size(); ++k) v = v || var(in.w[k]);
            if (v) mark(in.w[1]);
            continue;
          }
          if (!hasResult(in.op) || in.w.size() < 2 || !values_.count(in.w[1])) continue;
          bool v = false;
          if (in.op == OpLoad) {
            const uint32_t root = ptrs_.count(in.w[2]) ? ptrs_.at(in.w[2]).root : 0;
            if (!root) no("a load through a pointer that is not a variable's");
            const StorageClass sc = locals_.count(root) ? StorageClassFunction : globals_.at(root).second;
            if (sc == StorageClassFunction) {
              // lane storage: what each lane stored (varying, without tracking which stores were
              // uniform: correct, at the price of a uniform value kept per lane); a constant
              // table's element: varying where the index is
              v = locals_.at(root).table ? var(in.w[2]) : true;
            } else if (sc == StorageClassInput && fragment_) {
              // every fragment input differs between lanes (built-ins and locations alike)
              const BuiltIn bi2 = builtinOf(root);
              if (bi2 != BuiltInMax && bi2 != BuiltInFragCoord && bi2 != BuiltInFrontFacing &&
                  bi2 != BuiltInHelperInvocation)
                no("fragment built-in " + std::to_string(bi2));
              if (bi2 == BuiltInMax && (!has(root, DecorationLocation) || has(root, DecorationComponent)))
                no("a fragment input without a location of its own (Component)");
              v = true;
            } else if (sc == StorageClassOutput && fragment_) {
              v = true;  // what this lane stored
            } else if (sc == StorageClassInput) {
              const BuiltIn bi2 = builtinOf(root);
              if (bi2 == BuiltInGlobalInvocationId || bi2 == BuiltInLocalInvocationId ||
                  bi2 == BuiltInLocalInvocationIndex)
                v = true;
              else if (bi2 != BuiltInWorkgroupId && bi2 != BuiltInNumWorkgroups && bi2 != BuiltInWorkgroupSize)
                no("built-in " + std::to_string(bi2));
            } else if (sc == StorageClassStorageBuffer || (sc == StorageClassUniform && isBufferBlock(root))) {
              v = true;
            } else if (sc == StorageClassUniform || sc == StorageClassPushConstant) {
              v = var(in.w[2]);
            } else {
              no(sc == StorageClassWorkgroup ? "shared memory" : "a load from storage class " + std::to_string(sc));
            }
          } else if (in.op == OpImageRead) {
            v = true;
          } else {
            for (uint32_t o : operands(in)) v = v || var(o);
          }
          if (v) mark(in.w[1]);
        }
      }
      // Values leaving a divergent loop: varying (and assigned under the mask).
      for (auto& [id, val] : values_) {
        if (!val.block) continue;
        const size_t d = idx(val.block);
        for (size_t h : divergentLoops_) {
          const auto& in = construct_.at(h);
          if (!in[d]) continue;
          for (size_t u : uses[id])
            if (!in[u]) {
              if (!blended_.count(id)) {
                blended_.insert(id);
                changed = true;
              }
              mark(id);
            }
        }
      }
    }
  }

  // -- emission helpers ---------------------------------------------------------------------
  static std::string floatLit(uint32_t bits) {
    float f;
    std::memcpy(&f, &bits, 4);
    if (!std::isfinite(f)) return "std::bit_cast<float>(" + std::to_string(bits) + "u)";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%af", double(f));
    return buf;
  }
  std::string lit(uint32_t id, uint32_t k, Kind kind) const {
    const uint32_t bits = consts_.at(id)[k];
    switch (kind) {
      case Kind::F:
        return floatLit(bits);
      case Kind::I:
        return "int32_t(" + std::to_string(int64_t(int32_t(bits))) + ")";
      case Kind::U:
        return std::to_string(bits) + "u";
      case Kind::B:
        return bits ? "true" : "false";
      default:
        no("a constant of no value kind");
    }
  }
  Kind kindOfId(uint32_t id) const {
    if (consts_.count(id)) return kindOf(constType_.at(id));
    auto it = values_.find(id);
    if (it == values_.end()) no("an operand that is not a value");
    return it->second.kind;
  }
  uint32_t compsOf(uint32_t id) const {
    if (consts_.count(id)) return uint32_t(consts_.at(id).size());
    auto it = values_.find(id);
    if (it == values_.end()) no("an operand that is not a value");
    return it->second.comps;
  }
  std::string name(uint32_t id, uint32_t k) const { return "v" + hexId(id) + "_" + std::to_string(k); }

  // Component k of id as kind `want`, uniform (scalar) or varying (a lane vector).
  std::string op(uint32_t id, uint32_t k, Kind want, bool varying) const {
    const Kind have = kindOfId(id);
    const bool isConst = consts_.count(id) != 0;
    std::string s = isConst ? lit(id, k, have) : name(id, k);
    if (varying) {
      switch (want) {
        case Kind::F:
          if (have != Kind::F) no("a float operand of another kind");
          return "L::bcF(" + s + ")";
        case Kind::I:
          return "L::bcI(" + s + ")";
        case Kind::U:
          return "L::bcU(" + s + ")";
        case Kind::B:
          return "L::bm(" + s + ")";
        default:
          no("an operand of no value kind");
      }
    }
    if (var(id)) no("internal: a varying operand in uniform code");
    if (want == have) return s;
    if (want == Kind::I && have == Kind::U) return "int32_t(" + s + ")";
    if (want == Kind::U && have == Kind::I) return "uint32_t(" + s + ")";
    no("an operand of a mismatched kind");
  }
  static const char* ctype(Kind k, bool varying) {
    switch (k) {
      case Kind::F:
        return varying ? "F" : "float";
      case Kind::I:
        return varying ? "I" : "int32_t";
      case Kind::U:
        return varying ? "U" : "uint32_t";
      case Kind::B:
        return varying ? "M" : "bool";
      default:
        return "void";
    }
  }
  void line(const std::string& s) { out_ << std::string(size_t(indent_) * 2, ' ') << s << "\n"; }
  void open(const std::string& s) {
    line(s + " {");
    ++indent_;
  }
  void close() {
    --indent_;
    line("}");
  }
  std::string newMask() {
    const std::string m = "mk" + std::to_string(masks_++);
    return m;
  }

  // result id component k = expr (under `mask`: a blend where the id leaves a divergent loop)
  void assign(uint32_t id, uint32_t k, const std::string& expr, const std::string& mask) {
    if (blended_.count(id))
      line(name(id, k) + " = L::sel(" + mask + ", " + expr + ", " + name(id, k) + ");");
    else
      line(name(id, k) + " = " + expr + ";");
  }

  // -- control flow -------------------------------------------------------------------------
  struct LoopCtx {
    size_t header;
    uint32_t merge, cont;  // cont 0: a default-only switch (breakable, one trip)
    bool divergent;
    const LoopCtx* parent = nullptr;
    bool parentInBody = false;  // the enclosing loop's body holds this construct
    std::string lm, sk;         // lanes in the loop; lanes that continued this iteration (divergent)
    std::string brk, contLabel;
  };
  struct Ctx {
    uint32_t stop;  // the block that ends this region (0: none)
    const LoopCtx* loop;
    bool inBody;  // in the loop's body (a branch to its continue target is `continue`)
    std::string mask, refresh;
  };

  void phis(uint32_t from, uint32_t to, const std::string& mask) {
    const Block& b = blocks_[idx(to)];
    if (b.phis.empty()) return;
    std::vector<std::pair<std::string, std::string>> copies;
    for (auto& in : b.phis) {
      uint32_t value = 0;
      for (size_t k = 2; k + 1 < in.w.size(); k += 2)
        if (in.w[k + 1] == from) value = in.w[k];
      if (!value) no("a phi without a value for its predecessor");
      const uint32_t id = in.w[1];
      const Value& v = values_.at(id);
      for (uint32_t c = 0; c < v.comps; ++c) {
        std::string e = var(id) ? "L::sel(" + mask + ", " + op(value, c, v.kind, true) + ", " + name(id, c) + ")"
                                : op(value, c, v.kind, false);
        copies.push_back({name(id, c), e});
      }
    }
    open("");
    for (size_t i = 0; i < copies.size(); ++i)
      line("const auto t" + std::to_string(i) + " = " + copies[i].second + ";");
    for (size_t i = 0; i < copies.size(); ++i) line(copies[i].first + " = t" + std::to_string(i) + ";");
    close();
  }

  // A branch from `from` to `to` in region ctx: phis, then the region's end, a break, a
  // continue, or the next block.
  void goTo(uint32_t from, uint32_t to, const Ctx& ctx) {
    phis(from, to, ctx.mask);
    if (to == ctx.stop) return;
    if (leave(to, ctx)) return;
    emitBlocks(to, ctx, 0);
  }
  // A break or continue to `to` (its phis assigned): true when it is one.
  bool leave(uint32_t to, const Ctx& ctx) {
    if (!ctx.loop) return false;
    const LoopCtx& l = *ctx.loop;
    if (to == l.merge) {
      if (l.divergent)
        line(l.lm + " = " + l.lm + " & ~" + ctx.mask + ";");
      else
        line("goto " + l.brk + ";");
      return true;
    }
    // continue: to the innermost loop's continue target (from its body, also through switches)
    const LoopCtx* loop = &l;
    bool inBody = ctx.inBody;
    while (loop && loop->cont == 0) {
      inBody = loop->parentInBody;
      loop = loop->parent;
    }
    if (loop && to == loop->cont && inBody) {
      if (loop->divergent) {
        line(loop->sk + " = " + loop->sk + " | " + ctx.mask + ";");
        // lanes leaving a switch for the loop's continue leave the switch too
        for (const LoopCtx* s = &l; s != loop; s = s->parent)
          if (s->divergent) line(s->lm + " = " + s->lm + " & ~" + ctx.mask + ";");
      } else {
        line("goto " + loop->contLabel + ";");
      }
      return true;
    }
    return false;
  }

  void emitBlocks(uint32_t label, const Ctx& ctxIn, uint32_t loopAlreadyOpen) {
    Ctx ctx = ctxIn;
    int guards = 0;
    auto refreshGuard = [&] {
      line(ctx.mask + " = " + ctx.mask + " & " + ctx.refresh + ";");
      open("if (L::any(" + ctx.mask + "))");
      ++guards;
    };
    for (uint32_t b = label;;) {
      const size_t bi = idx(b);
      const Block& blk = blocks_[bi];
      if (blk.merge.op == OpLoopMerge && b != loopAlreadyOpen) {
        emitLoop(bi, ctx);
        const uint32_t m = blk.merge.w[0];
        refreshGuard();
        if (m == ctx.stop || leave(m, ctx)) break;
        b = m;
        continue;
      }
      if (emitted_.count(b)) no("unstructured control flow (a block reached twice)");
      emitted_.insert(b);
      for (auto& in : blk.body) emitInst(in, ctx.mask);
      const Inst& t = blk.term;
      if (t.op == OpBranch) {
        goTo(b, t.w[0], ctx);
        break;
      }
      if (t.op == OpBranchConditional) {
        const uint32_t c = t.w[0];
        const bool sel = blk.merge.op == OpSelectionMerge;
        Ctx arm = ctx;
        if (sel) arm.stop = blk.merge.w[0];
        if (!var(c)) {
          open("if (" + op(c, 0, Kind::B, false) + ")");
          goTo(b, t.w[1], arm);
          close();
          open("else");
          goTo(b, t.w[2], arm);
          close();
        } else {
          const std::string a = newMask(), e = newMask();
          line(a + " = " + ctx.mask + " & " + op(c, 0, Kind::B, true) + ";");
          line(e + " = " + ctx.mask + " & ~" + op(c, 0, Kind::B, true) + ";");
          open("if (L::any(" + a + "))");
          arm.mask = a;
          goTo(b, t.w[1], arm);
          close();
          open("if (L::any(" + e + "))");
          arm.mask = e;
          goTo(b, t.w[2], arm);
          close();
        }
        if (!sel) break;  // both arms went on to the region's end, a break or a continue
        const uint32_t m = blk.merge.w[0];
        refreshGuard();
        if (m == ctx.stop || leave(m, ctx)) break;
        b = m;
        continue;
      }
      if (t.op == OpSwitch) {  // default-only (analyseCfg): a one-trip breakable construct
        emitSwitch(bi, ctx);
        const uint32_t m = blk.merge.w[0];
        refreshGuard();
        if (m == ctx.stop || leave(m, ctx)) break;
        b = m;
        continue;
      }
      if (t.op == OpReturn) {
        line("alive = alive & ~" + ctx.mask + ";");
        if (ctx.loop && !ctx.loop->divergent) line("goto " + ctx.loop->brk + ";");
        break;
      }
      if (t.op == OpKill || t.op == OpTerminateInvocation) {
        // discard: the lanes end here, as the scalar invocation returns (or throws Discard) at
        // its discard, and never write (the rasterizer skips B.discarded's lanes).
        line("B.discarded = B.discarded | " + ctx.mask + ";");
        line("alive = alive & ~" + ctx.mask + ";");
        if (ctx.loop && !ctx.loop->divergent) line("goto " + ctx.loop->brk + ";");
        break;
      }
      if (t.op == OpUnreachable) break;
      no("terminator " + std::to_string(t.op));
    }
    while (guards--) close();
  }

  void emitSwitch(size_t h, Ctx& ctx) {
    const Block& blk = blocks_[h];
    LoopCtx l;
    l.header = h;
    l.merge = blk.merge.w[0];
    l.cont = 0;
    l.divergent = divergentLoops_.count(h) != 0;
    l.parent = ctx.loop;
    l.parentInBody = ctx.inBody;
    const std::string id = std::to_string(blk.label);
    l.brk = "brk" + id;
    line("// one-trip construct " + id + (l.divergent ? " (divergent)" : " (uniform)"));
    if (l.divergent) {
      l.lm = newMask();
      const std::string body = newMask();
      line(l.lm + " = " + ctx.mask + ";");
      line(body + " = " + l.lm + ";");
      phis(blk.label, blk.term.w[1], body);
      if (blk.term.w[1] != l.merge)
        emitBlocks(blk.term.w[1], Ctx{0, &l, ctx.inBody, body, "(" + l.lm + " & " + ctx.refresh + ")"}, 0);
    } else {
      const std::string body = newMask();
      line(body + " = " + ctx.mask + ";");
      phis(blk.label, blk.term.w[1], body);
      if (blk.term.w[1] != l.merge) emitBlocks(blk.term.w[1], Ctx{0, &l, ctx.inBody, body, ctx.refresh}, 0);
      line(l.brk + ":;");
    }
  }

  void emitLoop(size_t h, Ctx& ctx) {
    const Block& blk = blocks_[h];
    LoopCtx l;
    l.parent = ctx.loop;
    l.parentInBody = ctx.inBody;
    l.header = h;
    l.merge = blk.merge.w[0];
    l.cont = blk.merge.w[1];
    l.divergent = divergentLoops_.count(h) != 0;
    const std::string id = std::to_string(blk.label);
    l.brk = "brk" + id;
    l.contLabel = "cont" + id;
    line("// loop " + id + (l.divergent ? " (divergent: lanes leave it one by one)" : " (uniform)"));
    if (l.divergent) {
      l.lm = newMask();
      l.sk = newMask();
      const std::string body = newMask(), cont = newMask();
      line(l.lm + " = " + ctx.mask + ";");
      open("for (;;)");
      line(l.sk + " = M{};");
      line(body + " = " + l.lm + " & alive;");
      emitBlocks(blk.label, Ctx{l.cont, &l, true, body, "(" + l.lm + " & ~" + l.sk + " & alive)"}, blk.label);
      line(cont + " = " + l.lm + " & alive;");
      open("if (L::any(" + cont + "))");
      emitBlocks(l.cont, Ctx{blk.label, &l, false, cont, "(" + l.lm + " & alive)"}, 0);
      close();
      line("if (!L::any(" + l.lm + " & alive)) break;");
      close();
    } else {
      const std::string m = newMask();
      line(m + " = " + ctx.mask + ";");
      open("for (;;)");
      emitBlocks(blk.label, Ctx{l.cont, &l, true, m, ctx.refresh}, blk.label);
      line(l.contLabel + ":;");
      emitBlocks(l.cont, Ctx{blk.label, &l, false, m, ctx.refresh}, 0);
      line("if (!L::any(" + m + " & alive)) break;");
      close();
      line(l.brk + ":;");
    }
  }

  // -- instructions -------------------------------------------------------------------------
  // Per component: result = f(operand components), uniform or varying.
  void componentwise(const Inst& in, const std::string& mask, Kind opKind,
                     const std::function<std::string(const std::vector<std::string>&, bool)>& f,
                     const std::vector<uint32_t>& args) {
    const uint32_t id = in.w[1];
    const Value& v = values_.at(id);
    const bool vy = var(id);
    for (uint32_t c = 0; c < v.comps; ++c) {
      std::vector<std::string> a;
      for (uint32_t x : args)
        a.push_back(op(x, compsOf(x) == 1 ? 0 : c, opKind == Kind::None ? kindOfId(x) : opKind, vy));
      std::string e = f(a, vy);
      // the operation's kind -> the result's (integer ops computed as signed/unsigned)
      const auto isInt = [](Kind k) { return k == Kind::I || k == Kind::U; };
      if (isInt(opKind) && isInt(v.kind) && opKind != v.kind) {
        if (vy)
          e = std::string(v.kind == Kind::I ? "L::bcI(" : "L::bcU(") + e + ")";
        else
          e = std::string(v.kind == Kind::I ? "int32_t(" : "uint32_t(") + e + ")";
      }
      assign(id, c, e, mask);
    }
  }
  void binary(const Inst& in, const std::string& mask, Kind k, const std::string& o) {
    componentwise(in, mask, k,
                  [&](const std::vector<std::string>& a, bool) { return "(" + a[0] + " " + o + " " + a[1] + ")"; },
                  {in.w[2], in.w[3]});
  }
  // +, -, * of integers: a signed lane vector's through lanes.h's wrapping iadd / isub / imul
  // (lanes outside the mask are computed too, and may overflow); a scalar's, and unsigned ones, as
  // the C++ operator, the scalar translation's.
  void integer(const Inst& in, const std::string& mask, const std::string& o, const std::string& wrapping) {
    const Kind k = resultKind(in);
    componentwise(in, mask, k,
                  [&](const std::vector<std::string>& a, bool vy) {
                    return vy && k == Kind::I ? wrapping + "(" + a[0] + ", " + a[1] + ")"
                                              : "(" + a[0] + " " + o + " " + a[1] + ")";
                  },
                  {in.w[2], in.w[3]});
  }
  void call(const Inst& in, const std::string& mask, Kind k, const std::string& uni, const std::string& vary,
            const std::vector<uint32_t>& args) {
    componentwise(
        in, mask, k,
        [&](const std::vector<std::string>& a, bool vy) {
          std::string s = (vy ? vary : uni) + "(";
          for (size_t i = 0; i < a.size(); ++i) s += (i ? ", " : "") + a[i];
          return s + ")";
        },
        args);
  }
  void compare(const Inst& in, const std::string& mask, Kind k, const std::string& o, bool negate = false) {
    // varying: lanes.h's comparisons (4 lanes at a time; GCC's vector operators go lane by lane)
    const std::string f = o == "=="   ? "eq"
                          : o == "!=" ? "ne"
                          : o == "<"  ? "lt"
                          : o == ">"  ? "gt"
                          : o == "<=" ? "le"
                                      : "ge";
    componentwise(in, mask, k,
                  [&](const std::vector<std::string>& a, bool vy) {
                    std::string e =
                        vy ? "L::" + f + "(" + a[0] + ", " + a[1] + ")" : "(" + a[0] + " " + o + " " + a[1] + ")";
                    if (negate) e = vy ? "(~" + e + ")" : "(!" + e + ")";
                    return e;
                  },
                  {in.w[2], in.w[3]});
  }

  Kind resultKind(const Inst& in) const { return values_.at(in.w[1]).kind; }

  void emitInst(const Inst& in, const std::string& mask) {
    switch (in.op) {
      case OpAccessChain:
      case OpInBoundsAccessChain:
      case OpImage:
      case OpNop:
      case OpLine:
      case OpNoLine:
        return;
      case OpLoad:
        return emitLoad(in, mask);
      case OpStore:
        return emitStore(in, mask);
      case OpCopyObject: {
        const Value& v = values_.at(in.w[1]);
        for (uint32_t c = 0; c < v.comps; ++c) assign(in.w[1], c, op(in.w[2], c, v.kind, var(in.w[1])), mask);
        return;
      }
      case OpCompositeConstruct: {
        const Value& v = values_.at(in.w[1]);
        uint32_t c = 0;
        for (size_t k = 2; k < in.w.size(); ++k)
          for (uint32_t j = 0; j < compsOf(in.w[k]); ++j)
            assign(in.w[1], c++, op(in.w[k], j, v.kind, var(in.w[1])), mask);
        if (c != v.comps) no("a composite of arrays or structs");
        return;
      }
      case OpCompositeExtract:
      case OpCompositeInsert: {
        const bool insert = in.op == OpCompositeInsert;
        const uint32_t src = insert ? in.w[3] : in.w[2];
        const uint32_t srcType = consts_.count(src) ? constType_.at(src) : values_.at(src).type;
        uint32_t first = 0, t = srcType;
        for (size_t k = insert ? 4 : 3; k < in.w.size(); ++k) {
          const Type& ty = types_.at(t);
          if (ty.op != OpTypeVector && ty.op != OpTypeMatrix) no("a composite of arrays or structs");
          first += in.w[k] * flatCount(ty.elem);
          t = ty.elem;
        }
        const Value& v = values_.at(in.w[1]);
        if (!insert) {
          for (uint32_t c = 0; c < v.comps; ++c) assign(in.w[1], c, op(src, first + c, v.kind, var(in.w[1])), mask);
        } else {
          const uint32_t n = flatCount(t);
          for (uint32_t c = 0; c < v.comps; ++c)
            assign(in.w[1], c,
                   c >= first && c < first + n
                       ? op(in.w[2], compsOf(in.w[2]) == 1 ? 0 : c - first, v.kind, var(in.w[1]))
                       : op(src, c, v.kind, var(in.w[1])),
                   mask);
        }
        return;
      }
      case OpVectorShuffle: {
        const Value& v = values_.at(in.w[1]);
        const uint32_t n1 = compsOf(in.w[2]);
        for (uint32_t c = 0; c < v.comps; ++c) {
          const uint32_t s = in.w[4 + c];
          if (s == 0xffffffffu) no("an undefined shuffle component");
          assign(in.w[1], c, s < n1 ? op(in.w[2], s, v.kind, var(in.w[1])) : op(in.w[3], s - n1, v.kind, var(in.w[1])),
                 mask);
        }
        return;
      }
      case OpFAdd:
        return binary(in, mask, Kind::F, "+");
      case OpFSub:
        return binary(in, mask, Kind::F, "-");
      case OpFMul:
        return binary(in, mask, Kind::F, "*");
      case OpFDiv:
        return binary(in, mask, Kind::F, "/");
      case OpVectorTimesScalar:
        return binary(in, mask, Kind::F, "*");
      case OpFNegate:
        return componentwise(in, mask, Kind::F,
                             [](const std::vector<std::string>& a, bool) { return "(-" + a[0] + ")"; }, {in.w[2]});
      case OpFMod:
        return call(in, mask, Kind::F, "::squall::cpu::glsl::mod", "L::fmod", {in.w[2], in.w[3]});
      case OpIAdd:
        return integer(in, mask, "+", "L::iadd");
      case OpISub:
        return integer(in, mask, "-", "L::isub");
      case OpIMul:
        return integer(in, mask, "*", "L::imul");
      case OpSNegate:
        return componentwise(in, mask, resultKind(in),
                             [&](const std::vector<std::string>& a, bool vy) {
                               return vy && resultKind(in) == Kind::I ? "L::ineg(" + a[0] + ")" : "(-" + a[0] + ")";
                             },
                             {in.w[2]});
      case OpSDiv:
        return componentwise(in, mask, Kind::I,
                             [](const std::vector<std::string>& a, bool vy) {
                               return vy ? "L::sdiv(" + a[0] + ", " + a[1] + ")" : "(" + a[0] + " / " + a[1] + ")";
                             },
                             {in.w[2], in.w[3]});
      case OpSRem:
        return componentwise(in, mask, Kind::I,
                             [](const std::vector<std::string>& a, bool vy) {
                               return vy ? "L::srem(" + a[0] + ", " + a[1] + ")" : "(" + a[0] + " % " + a[1] + ")";
                             },
                             {in.w[2], in.w[3]});
      // OpSMod: the scalar translation writes C++'s `%` for it as for OpSRem (SPIRV-Cross), a
      // remainder with the dividend's sign; the same here, so that the bits agree (GLSL leaves `%`
      // of negative operands undefined).
      case OpSMod:
        return componentwise(in, mask, Kind::I,
                             [](const std::vector<std::string>& a, bool vy) {
                               return vy ? "L::srem(" + a[0] + ", " + a[1] + ")" : "(" + a[0] + " % " + a[1] + ")";
                             },
                             {in.w[2], in.w[3]});
      case OpUDiv:
        return componentwise(in, mask, Kind::U,
                             [](const std::vector<std::string>& a, bool vy) {
                               return vy ? "L::udiv(" + a[0] + ", " + a[1] + ")" : "(" + a[0] + " / " + a[1] + ")";
                             },
                             {in.w[2], in.w[3]});
      case OpUMod:
        return componentwise(in, mask, Kind::U,
                             [](const std::vector<std::string>& a, bool vy) {
                               return vy ? "L::umod(" + a[0] + ", " + a[1] + ")" : "(" + a[0] + " % " + a[1] + ")";
                             },
                             {in.w[2], in.w[3]});
      case OpShiftLeftLogical: {
        const Kind k = resultKind(in);
        return componentwise(in, mask, k,
                             [](const std::vector<std::string>& a, bool vy) {
                               return vy ? "L::shl(" + a[0] + ", " + a[1] + ")" : "(" + a[0] + " << " + a[1] + ")";
                             },
                             {in.w[2], in.w[3]});
      }
      case OpShiftRightLogical:
        return componentwise(in, mask, Kind::U,
                             [](const std::vector<std::string>& a, bool vy) {
                               return vy ? "L::shr(" + a[0] + ", " + a[1] + ")" : "(" + a[0] + " >> " + a[1] + ")";
                             },
                             {in.w[2], in.w[3]});
      case OpShiftRightArithmetic:
        return componentwise(in, mask, Kind::I,
                             [](const std::vector<std::string>& a, bool vy) {
                               return vy ? "L::sar(" + a[0] + ", " + a[1] + ")" : "(" + a[0] + " >> " + a[1] + ")";
                             },
                             {in.w[2], in.w[3]});
      case OpBitwiseAnd:
        return binary(in, mask, resultKind(in), "&");
      case OpBitwiseOr:
        return binary(in, mask, resultKind(in), "|");
      case OpBitwiseXor:
        return binary(in, mask, resultKind(in), "^");
      case OpNot:
        return componentwise(in, mask, resultKind(in),
                             [](const std::vector<std::string>& a, bool) { return "(~" + a[0] + ")"; }, {in.w[2]});
      // Comparisons as the scalar translation's C++ operators (SPIRV-Cross writes the unordered
      // ones as the negated ordered ones).
      case OpFOrdEqual:
        return compare(in, mask, Kind::F, "==");
      case OpFOrdNotEqual:
      case OpFUnordNotEqual:
        return compare(in, mask, Kind::F, "!=");
      case OpFOrdLessThan:
        return compare(in, mask, Kind::F, "<");
      case OpFOrdGreaterThan:
        return compare(in, mask, Kind::F, ">");
      case OpFOrdLessThanEqual:
        return compare(in, mask, Kind::F, "<=");
      case OpFOrdGreaterThanEqual:
        return compare(in, mask, Kind::F, ">=");
      case OpFUnordLessThan:
        return compare(in, mask, Kind::F, ">=", true);
      case OpFUnordGreaterThan:
        return compare(in, mask, Kind::F, "<=", true);
      case OpFUnordLessThanEqual:
        return compare(in, mask, Kind::F, ">", true);
      case OpFUnordGreaterThanEqual:
        return compare(in, mask, Kind::F, "<", true);
      case OpIEqual:
        return compare(in, mask, kindOfId(in.w[2]) == Kind::I ? Kind::I : Kind::U, "==");
      case OpINotEqual:
        return compare(in, mask, kindOfId(in.w[2]) == Kind::I ? Kind::I : Kind::U, "!=");
      case OpSLessThan:
        return compare(in, mask, Kind::I, "<");
      case OpSGreaterThan:
        return compare(in, mask, Kind::I, ">");
      case OpSLessThanEqual:
        return compare(in, mask, Kind::I, "<=");
      case OpSGreaterThanEqual:
        return compare(in, mask, Kind::I, ">=");
      case OpULessThan:
        return compare(in, mask, Kind::U, "<");
      case OpUGreaterThan:
        return compare(in, mask, Kind::U, ">");
      case OpULessThanEqual:
        return compare(in, mask, Kind::U, "<=");
      case OpUGreaterThanEqual:
        return compare(in, mask, Kind::U, ">=");
      case OpLogicalAnd:
        return componentwise(
            in, mask, Kind::B,
            [](const std::vector<std::string>& a, bool vy) { return "(" + a[0] + (vy ? " & " : " && ") + a[1] + ")"; },
            {in.w[2], in.w[3]});
      case OpLogicalOr:
        return componentwise(
            in, mask, Kind::B,
            [](const std::vector<std::string>& a, bool vy) { return "(" + a[0] + (vy ? " | " : " || ") + a[1] + ")"; },
            {in.w[2], in.w[3]});
      case OpLogicalNot:
        return componentwise(in, mask, Kind::B,
                             [](const std::vector<std::string>& a, bool vy) { return (vy ? "(~" : "(!") + a[0] + ")"; },
                             {in.w[2]});
      case OpLogicalEqual:
        return componentwise(in, mask, Kind::B,
                             [](const std::vector<std::string>& a, bool vy) {
                               return vy ? "(~(" + a[0] + " ^ " + a[1] + "))" : "(" + a[0] + " == " + a[1] + ")";
                             },
                             {in.w[2], in.w[3]});
      case OpLogicalNotEqual:
        return componentwise(in, mask, Kind::B,
                             [](const std::vector<std::string>& a, bool vy) {
                               return vy ? "(" + a[0] + " ^ " + a[1] + ")" : "(" + a[0] + " != " + a[1] + ")";
                             },
                             {in.w[2], in.w[3]});
      case OpSelect: {
        const uint32_t id = in.w[1];
        const Value& v = values_.at(id);
        const bool vy = var(id);
        for (uint32_t c = 0; c < v.comps; ++c) {
          const std::string cond = op(in.w[2], compsOf(in.w[2]) == 1 ? 0 : c, Kind::B, vy);
          const std::string a = op(in.w[3], c, v.kind, vy), e = op(in.w[4], c, v.kind, vy);
          assign(id, c, vy ? "L::sel(" + cond + ", " + a + ", " + e + ")" : "(" + cond + " ? " + a + " : " + e + ")",
                 mask);
        }
        return;
      }
      case OpAny:
      case OpAll: {
        const uint32_t id = in.w[1];
        const bool vy = var(id);
        std::string e;
        for (uint32_t c = 0; c < compsOf(in.w[2]); ++c)
          e += (c ? (vy ? (in.op == OpAny ? " | " : " & ") : (in.op == OpAny ? " || " : " && ")) : "") +
               op(in.w[2], c, Kind::B, vy);
        assign(id, 0, "(" + e + ")", mask);
        return;
      }
      case OpDot: {
        const uint32_t id = in.w[1];
        const bool vy = var(id);
        const uint32_t n = compsOf(in.w[2]);
        std::vector<std::string> t;
        for (uint32_t c = 0; c < n; ++c)
          t.push_back("(" + op(in.w[2], c, Kind::F, vy) + " * " + op(in.w[3], c, Kind::F, vy) + ")");
        assign(id, 0, dotSum(t), mask);
        return;
      }
      case OpConvertSToF:
        return call(in, mask, Kind::I, "float", "L::s2f", {in.w[2]});
      case OpConvertUToF:
        return call(in, mask, Kind::U, "float", "L::u2f", {in.w[2]});
      case OpConvertFToS:
        return call(in, mask, Kind::F, "int32_t", "L::f2s", {in.w[2]});
      case OpConvertFToU:
        return call(in, mask, Kind::F, "uint32_t", "L::f2u", {in.w[2]});
      case OpBitcast: {
        const Kind to = resultKind(in), from = kindOfId(in.w[2]);
        if (to == from || (to != Kind::F && from != Kind::F))
          return componentwise(in, mask, to, [](const std::vector<std::string>& a, bool) { return a[0]; }, {in.w[2]});
        if (to == Kind::F) return call(in, mask, from, "std::bit_cast<float>", "L::asF", {in.w[2]});
        return call(in, mask, Kind::F, to == Kind::I ? "std::bit_cast<int32_t>" : "std::bit_cast<uint32_t>",
                    to == Kind::I ? "L::asI" : "L::asU", {in.w[2]});
      }
      case OpExtInst:
        return emitExt(in, mask);
      case OpArrayLength: {  // RuntimeArray::length(): the bound range's bytes from the array / stride
        const uint32_t root = ptrs_.at(in.w[2]).root;
        const uint32_t block = types_.at(globals_.at(root).first).elem;
        const uint32_t m = in.w[3];
        const uint32_t arrayType = types_.at(block).members.at(m);
        line("{ const std::byte* p = b.buffers[::squall::cpu::Bindings::slot(" +
             std::to_string(dec(root, DecorationDescriptorSet)) + ", " + std::to_string(dec(root, DecorationBinding)) +
             ")].data + " + std::to_string(memberDec(block, m, DecorationOffset)) + "; " + name(in.w[1], 0) + " = " +
             ctype(resultKind(in), false) + "(int32_t(::squall::cpu::detail::boundBytesFrom(p) / " +
             std::to_string(dec(arrayType, DecorationArrayStride)) + ")); }");
        return;
      }
      case OpDPdx:
      case OpDPdxFine:
      case OpDPdxCoarse:
        return derivative(in, mask, "dfdx");
      case OpDPdy:
      case OpDPdyFine:
      case OpDPdyCoarse:
        return derivative(in, mask, "dfdy");
      case OpFwidth:
      case OpFwidthFine:
      case OpFwidthCoarse:
        return derivative(in, mask, "fwidth");
      case OpImageSampleImplicitLod:
      case OpImageSampleDrefImplicitLod:
        if (!fragment_) no(opName(in.op));
        return emitImage(in, mask);
      case OpImageFetch:
      case OpImageSampleExplicitLod:
      case OpImageSampleDrefExplicitLod:
      case OpImageRead:
      case OpImageQuerySizeLod:
      case OpImageQuerySize:
        return emitImage(in, mask);
      case OpImageWrite:
        return emitImageWrite(in, mask);
      case OpMatrixTimesVector:
      case OpVectorTimesMatrix:
        return matrixProduct(in, mask);
      case OpIsNan:  // std::isnan (glm::isnan's); x != x per lane, the same without -ffast-math
      case OpIsInf:  // std::isinf: |x| == infinity
        return componentwise(in, mask, Kind::F,
                             [&](const std::vector<std::string>& a, bool vy) {
                               if (in.op == OpIsNan)
                                 return vy ? "L::ne(" + a[0] + ", " + a[0] + ")" : "std::isnan(" + a[0] + ")";
                               return vy ? "L::eq(L::fabs(" + a[0] + "), L::bcF(INFINITY))"
                                         : "std::isinf(" + a[0] + ")";
                             },
                             {in.w[2]});
      case OpControlBarrier:
        no("barrier() (OpControlBarrier)");
      case OpMemoryBarrier:
        no("memory barriers");
      default:
        if (in.op >= OpAtomicLoad && in.op <= OpAtomicXor) no("atomics");
        no(opName(in.op));
    }
  }

  // dFdx / dFdy / fwidth (fine and coarse alike, as the scalar runtime's): lane shuffles within
  // each quad (lanes.h Ops::dfdx); of a uniform value, what four equal lanes give (x - x).
  void derivative(const Inst& in, const std::string& mask, const std::string& f) {
    if (!fragment_) no("derivatives outside a fragment shader");
    componentwise(in, mask, Kind::F,
                  [&](const std::vector<std::string>& a, bool vy) {
                    if (vy) return "L::" + f + "(" + a[0] + ")";
                    if (f == "fwidth") return "::squall::cpu::lanes::uniformFwidth(" + a[0] + ")";
                    return "(" + a[0] + " - " + a[0] + ")";
                  },
                  {in.w[2]});
  }

  // M * v and v * M of square matrices, summed as GLM's operator* (glm/detail/type_mat2x2.inl,
  // type_mat3x3.inl, type_mat4x4.inl, the versions this build's scalar translation compiles
  // against): M * v row r = m[0][r]*v.x + m[1][r]*v.y (+ m[2][r]*v.z) left to right for 2 and 3
  // columns, (m[0][r]*v0 + m[1][r]*v1) + (m[2][r]*v2 + m[3][r]*v3) for 4 (Add0 + Add1); v * M
  // component c = m[c][0]*v0 + m[c][1]*v1 + ... left to right for every size. Non-square
  // matrices have other sums: refused (they run scalar).
  void matrixProduct(const Inst& in, const std::string& mask) {
    const bool mv = in.op == OpMatrixTimesVector;
    const uint32_t mat = mv ? in.w[2] : in.w[3], vec = mv ? in.w[3] : in.w[2];
    const uint32_t matType = consts_.count(mat) ? constType_.at(mat) : values_.at(mat).type;
    const Type& mt = types_.at(matType);
    const uint32_t cols = mt.count, rows = flatCount(mt.elem);
    if (mt.op != OpTypeMatrix || cols != rows || cols < 2 || cols > 4) no(opName(in.op) + " of a non-square matrix");
    const uint32_t id = in.w[1];
    const bool vy = var(id);
    auto m = [&](uint32_t c, uint32_t r) { return op(mat, c * rows + r, Kind::F, vy); };
    for (uint32_t k = 0; k < rows; ++k) {
      std::vector<std::string> t;
      for (uint32_t j = 0; j < cols; ++j)
        t.push_back("(" + (mv ? m(j, k) : m(k, j)) + " * " + op(vec, j, Kind::F, vy) + ")");
      std::string e = "(" + t[0] + " + " + t[1] + ")";
      if (cols == 3) e = "(" + e + " + " + t[2] + ")";
      if (cols == 4)
        e = mv ? "(" + e + " + (" + t[2] + " + " + t[3] + "))" : "((" + e + " + " + t[2] + ") + " + t[3] + ")";
      assign(id, k, e, mask);
    }
  }

  // GLM's dot: (a*b) summed as compute_dot does: x + y; x + y + z; (x + y) + (z + w).
  static std::string dotSum(const std::vector<std::string>& t) {
    if (t.size() == 1) return t[0];
    if (t.size() == 2) return "(" + t[0] + " + " + t[1] + ")";
    if (t.size() == 3) return "((" + t[0] + " + " + t[1] + ") + " + t[2] + ")";
    return "((" + t[0] + " + " + t[1] + ") + (" + t[2] + " + " + t[3] + "))";
  }

  void emitExt(const Inst& in, const std::string& mask) {
    if (in.w[2] != glsl_) no("an extended instruction outside GLSL.std.450");
    const uint32_t id = in.w[1];
    const uint32_t e = in.w[3];
    const std::vector<uint32_t> args(in.w.begin() + 4, in.w.end());
    const std::string G = "::squall::cpu::glsl::";
    switch (e) {
      case GLSLstd450FAbs:
        return componentwise(
            in, mask, Kind::F,
            [](const std::vector<std::string>& a, bool vy) {
              return vy ? "L::fabs(" + a[0] + ")" : "(" + a[0] + " >= 0.0f ? " + a[0] + " : -" + a[0] + ")";
            },
            args);
      case GLSLstd450SAbs:  // glm's compute_abs<int, true>: x >= 0 ? x : -x
        return componentwise(
            in, mask, Kind::I,
            [](const std::vector<std::string>& a, bool vy) {
              return vy ? "L::sabs(" + a[0] + ")" : "(" + a[0] + " >= 0 ? " + a[0] + " : -" + a[0] + ")";
            },
            args);
      case GLSLstd450FSign:  // glm::sign: 1 above 0, -1 below, else 0 (NaN and -0 too: +0)
        return componentwise(
            in, mask, Kind::F,
            [](const std::vector<std::string>& a, bool vy) {
              return vy ? "L::sel(L::gt(" + a[0] + ", F{}), L::bcF(1.0f), L::sel(L::lt(" + a[0] +
                              ", F{}), L::bcF(-1.0f), F{}))"
                        : "(" + a[0] + " > 0.0f ? 1.0f : (" + a[0] + " < 0.0f ? -1.0f : 0.0f))";
            },
            args);
      case GLSLstd450Floor:
        return call(in, mask, Kind::F, "std::floor", "L::floor", args);
      case GLSLstd450Ceil:
        return call(in, mask, Kind::F, "std::ceil", "L::ceil", args);
      case GLSLstd450Trunc:
        return call(in, mask, Kind::F, "std::trunc", "L::trunc", args);
      case GLSLstd450Fract:
        return call(in, mask, Kind::F, G + "fract", "L::fract", args);
      case GLSLstd450FMin:
        return call(in, mask, Kind::F, G + "min", "L::fmin", args);
      case GLSLstd450FMax:
        return call(in, mask, Kind::F, G + "max", "L::fmax", args);
      case GLSLstd450SMin:
        return call(in, mask, Kind::I, G + "min", "L::smin", args);
      case GLSLstd450SMax:
        return call(in, mask, Kind::I, G + "max", "L::smax", args);
      case GLSLstd450UMin:
        return call(in, mask, Kind::U, G + "min", "L::umin", args);
      case GLSLstd450UMax:
        return call(in, mask, Kind::U, G + "max", "L::umax", args);
      case GLSLstd450FClamp:
        return call(in, mask, Kind::F, G + "clamp", "L::fclamp", args);
      case GLSLstd450SClamp:
        return call(in, mask, Kind::I, G + "clamp", "L::sclamp", args);
      case GLSLstd450UClamp:
        return call(in, mask, Kind::U, G + "clamp", "L::uclamp", args);
      case GLSLstd450FMix:
        return call(in, mask, Kind::F, G + "mix", "L::mix", args);
      case GLSLstd450Step:
        return call(in, mask, Kind::F, G + "step", "L::step", args);
      case GLSLstd450SmoothStep:
        return call(in, mask, Kind::F, G + "smoothstep", "L::smoothstep", args);
      case GLSLstd450Sqrt:
        return call(in, mask, Kind::F, "std::sqrt", "L::sqrt", args);
      case GLSLstd450InverseSqrt:
        return call(in, mask, Kind::F, G + "inversesqrt", "L::inversesqrt", args);
      case GLSLstd450Sin:
        return call(in, mask, Kind::F, G + "sin", "L::sin", args);
      case GLSLstd450Cos:
        return call(in, mask, Kind::F, G + "cos", "L::cos", args);
      case GLSLstd450Exp:
        return call(in, mask, Kind::F, G + "exp", "L::exp", args);
      case GLSLstd450Exp2:
        return call(in, mask, Kind::F, G + "exp2", "L::exp2", args);
      case GLSLstd450Log:
        return call(in, mask, Kind::F, G + "log", "L::log", args);
      case GLSLstd450Log2:
        return call(in, mask, Kind::F, G + "log2", "L::log2", args);
      case GLSLstd450Pow:
        return call(in, mask, Kind::F, G + "pow", "L::pow", args);
      case GLSLstd450Atan:
        return call(in, mask, Kind::F, G + "atan", "L::atan", args);
      case GLSLstd450Atan2:
        return call(in, mask, Kind::F, G + "atan", "L::atan2", args);
      case GLSLstd450Length:
      case GLSLstd450Distance:
      case GLSLstd450Normalize: {
        // glm::length(v) = sqrt(dot(v, v)) (a scalar: abs); distance(p0, p1) = length(p1 - p0);
        // normalize(v) = v * inversesqrt(dot(v, v)) (func_geometric.inl).
        const bool vy = var(id);
        const uint32_t n = compsOf(args[0]);
        if (n == 1) no("length/normalize of a scalar");
        std::vector<std::string> c(n), t;
        for (uint32_t k = 0; k < n; ++k)
          c[k] = e == GLSLstd450Distance ? "(" + op(args[1], k, Kind::F, vy) + " - " + op(args[0], k, Kind::F, vy) + ")"
                                         : op(args[0], k, Kind::F, vy);
        for (uint32_t k = 0; k < n; ++k) t.push_back("(" + c[k] + " * " + c[k] + ")");
        const std::string d = dotSum(t);
        if (e != GLSLstd450Normalize) {
          assign(id, 0, (vy ? "L::sqrt(" : "std::sqrt(") + d + ")", mask);
        } else {
          const std::string r = vy ? "L::inversesqrt(" + d + ")" : G + "inversesqrt(" + d + ")";
          for (uint32_t k = 0; k < n; ++k) assign(id, k, "(" + c[k] + " * " + r + ")", mask);
        }
        return;
      }
      case GLSLstd450Reflect: {
        // glm::reflect(I, N) = I - N * dot(N, I) * 2 (func_geometric.inl compute_reflect): per
        // component I[k] - ((N[k] * d) * 2), d summed as dot.
        const bool vy = var(id);
        const uint32_t n = compsOf(args[0]);
        std::vector<std::string> t;
        for (uint32_t k = 0; k < n; ++k)
          t.push_back("(" + op(args[1], k, Kind::F, vy) + " * " + op(args[0], k, Kind::F, vy) + ")");
        open("");
        line(std::string(vy ? "const F" : "const float") + " d = " + dotSum(t) + ";");
        for (uint32_t k = 0; k < n; ++k)
          assign(id, k,
                 "(" + op(args[0], k, Kind::F, vy) + " - ((" + op(args[1], k, Kind::F, vy) + " * d) * " +
                     (vy ? "L::bcF(2.0f)" : std::string("2.0f")) + "))",
                 mask);
        close();
        return;
      }
      default:
        no("GLSL.std.450 instruction " + std::to_string(e));
    }
  }

  // -- resources ----------------------------------------------------------------------------
  std::string resource(uint32_t id) {
    auto it = resources_.find(id);
    if (it == resources_.end()) no("an image operand of unknown origin");
    const uint32_t root = it->second;
    if (!declaredResources_.count(root)) {
      const Type& pt = types_.at(globals_.at(root).first);
      const Type& t0 = types_.at(pt.elem);
      const bool sampled = t0.op == OpTypeSampledImage;
      const Type& img = sampled ? types_.at(t0.elem) : t0;
      const Kind k = kindOf(img.elem);
      std::string prefix = k == Kind::I ? "i" : k == Kind::U ? "u" : "";
      std::string dim;
      if (img.dim == Dim2D)
        dim = img.arrayed ? "2DArray" : "2D";
      else if (img.dim == Dim3D && !img.arrayed)
        dim = "3D";
      else if (img.dim == DimCube && !img.arrayed && sampled)
        dim = "Cube";
      else
        no("this image dimension");
      if (img.ms) no("multisampled images");
      if (img.depth == 1 && (!sampled || k != Kind::F)) no("a depth image that is not a float sampler");
      // (depth 1: images.h's sampler2DShadow, sampler2DArrayShadow, samplerCubeShadow)
      const std::string type = prefix + (sampled ? "sampler" : "image") + dim + (img.depth == 1 ? "Shadow" : "");
      declaredResources_[root] = {type,
                                  "::squall::cpu::Bindings::slot(" +
                                      std::to_string(dec(root, DecorationDescriptorSet)) + ", " +
                                      std::to_string(dec(root, DecorationBinding)) + ")",
                                  sampled, img.dim == Dim2D && !img.arrayed ? 2u : 3u};
    }
    return "r" + hexId(root);
  }
  struct ResourceInfo {
    std::string type;
    std::string slot;
    bool sampled;
    uint32_t coordDims;
  };

  // A per-lane (or once, when uniform) call of the scalar runtime's function; `call` is the
  // C++ expression with `l` the lane; its result components go to the id's components.
  void laneCall(uint32_t id, const std::string& mask, const std::string& callExpr, bool hasResultValue) {
    const bool vy = id && var(id);
    const uint32_t n = id ? values_.at(id).comps : 0;
    if (!vy) {
      open("");
      line("const int l = L::firstLane(" + mask + ");");
      line("B.at(l);");
      if (hasResultValue) {
        line("const auto r = " + callExpr + ";");
        for (uint32_t c = 0; c < n; ++c) line(name(id, c) + " = r[" + std::to_string(c) + "];");
      } else {
        line(callExpr + ";");
      }
      close();
      return;
    }
    open("for (int l = 0; l < N; ++l)");
    open("if (" + mask + "[l])");
    line("B.at(l);");
    if (hasResultValue) {
      line("const auto r = " + callExpr + ";");
      for (uint32_t c = 0; c < n; ++c) line(name(id, c) + "[l] = r[" + std::to_string(c) + "];");
    } else {
      line(callExpr + ";");
    }
    close();
    close();
  }
  std::string laneVec(const char* glmType, uint32_t id, uint32_t n) const {
    std::string s = std::string(glmType) + "(";
    for (uint32_t c = 0; c < n; ++c) s += (c ? ", " : "") + laneOf(id, c);
    return s + ")";
  }
  std::string laneOf(uint32_t id, uint32_t c) const {
    const std::string base = consts_.count(id) ? lit(id, c, kindOfId(id)) : name(id, c);
    if (kindOfId(id) == Kind::B) return "L::atB(" + base + ", l)";
    return "L::at(" + base + ", l)";
  }

  void emitImage(const Inst& in, const std::string& mask) {
    const uint32_t id = in.w[1];
    const std::string r = resource(in.w[2]);
    const ResourceInfo& ri = declaredResources_.at(resources_.at(in.w[2]));
    const std::string G = "::squall::cpu::glsl::";
    const uint32_t n = values_.at(id).comps;
    if (in.op == OpImageQuerySize || in.op == OpImageQuerySizeLod) {
      const std::string e = in.op == OpImageQuerySize ? G + "imageSize(" + r + ")"
                                                      : G + "textureSize(" + r + ", " + laneOf(in.w[3], 0) + ")";
      if (var(id)) no("internal: a varying image size");
      open("");
      line("const int l = 0;");
      line("const auto r = " + e + ";");
      for (uint32_t c = 0; c < n; ++c)
        line(name(id, c) + " = " + (values_.at(id).kind == Kind::U ? "uint32_t" : "int32_t") + "(r[" +
             std::to_string(c) + "]);");
      close();
      return;
    }
    const uint32_t coord = in.w[3];
    const uint32_t cn = compsOf(coord);
    const bool shadow = ri.type.size() > 6 && ri.type.compare(ri.type.size() - 6, 6, "Shadow") == 0;
    const bool dref = in.op == OpImageSampleDrefImplicitLod || in.op == OpImageSampleDrefExplicitLod;
    if (shadow != dref) no("this lookup on this sampler (a shadow sampler's lookups compare, the others' do not)");
    if (in.op == OpImageSampleDrefExplicitLod) {
      // A compare at an explicit level 0 on a 2D-array shadow sampler (a compute shader's
      // texture()): GLSL has no textureLod for it, and the scalar translation (SPIRV-Cross) writes
      // textureGrad(s, vec4(coord, ref), vec2(0), vec2(0)), the level from zero gradients
      // (images.h gradientLod: -1000); the same call per lane. Other levels and other shadow
      // samplers (whose translation this emitter has not been checked against) run scalar.
      const bool zeroLod = in.w.size() == 7 && in.w[5] == ImageOperandsLodMask && consts_.count(in.w[6]) &&
                           consts_.at(in.w[6]).size() == 1 && consts_.at(in.w[6])[0] == 0u;
      if (!zeroLod || ri.type != "sampler2DArrayShadow")
        no("a shadow lookup at an explicit level other than 0 or on a shadow sampler other than a 2D array's");
      if (cn < 3) no("a shadow lookup's coordinate of too few components");
      const std::string v = "glm::vec4(" + laneOf(coord, 0) + ", " + laneOf(coord, 1) + ", " + laneOf(coord, 2) +
                            ", " + laneOf(in.w[4], 0) + ")";
      laneCall(id, mask, "glm::vec1(" + G + "textureGrad(" + r + ", " + v + ", glm::vec2(0.0f), glm::vec2(0.0f)))",
               true);
      return;
    }
    if (in.op == OpImageRead) {
      if (ri.sampled || (in.w.size() > 4 && !onlySignedness(in.w[4]))) no("image read operands");
      laneCall(id, mask, G + "imageLoad(" + r + ", " + laneVec(cn == 2 ? "glm::ivec2" : "glm::ivec3", coord, cn) + ")",
               true);
      return;
    }
    const uint32_t mask0 = in.w.size() > 4 ? in.w[4] : 0;
    if (in.op == OpImageFetch) {
      if (mask0 != 0 && mask0 != ImageOperandsLodMask) no("texelFetch operands other than the level");
      if (var(id) && ri.type == "sampler2D" && cn == 2 && (mask0 == 0 || !var(in.w[5]))) {
        // a float 2D sampler at a uniform level: the lanes in one call (lanes.h texelFetchLanes:
        // in-range lanes decoded lane-wide, the others through glsl::texelFetch, which reports)
        open("");
        line("F t[4];");
        line("::squall::cpu::lanes::texelFetchLanes<N>(" + r + ", " + op(coord, 0, Kind::I, true) + ", " +
             op(coord, 1, Kind::I, true) + ", " + (mask0 ? op(in.w[5], 0, Kind::I, false) : std::string("0")) + ", " +
             mask + ", B, t);");
        for (uint32_t c = 0; c < n; ++c) assign(id, c, "t[" + std::to_string(c) + "]", mask);
        close();
        return;
      }
      const std::string lod = mask0 ? laneOf(in.w[5], 0) : "0";
      laneCall(
          id, mask,
          G + "texelFetch(" + r + ", " + laneVec(cn == 2 ? "glm::ivec2" : "glm::ivec3", coord, cn) + ", " + lod + ")",
          true);
      return;
    }
    if (in.op == OpImageSampleImplicitLod || in.op == OpImageSampleDrefImplicitLod) {
      // texture(s, coord[, bias]): the level from the coordinates' derivatives across the quad,
      // as images.h's implicitLod computes it (gradientLod's arithmetic, the same: the larger
      // of the two axes' squared scale factors, 0.5 * log2), plus the bias; then the lookup at
      // that level, lane by lane (a level per lane), as the scalar texture() does. A shadow
      // lookup (OpImageSampleDrefImplicitLod, the reference a separate operand): the scalar
      // translation's texture(s, vecN(coord, ref)) takes the level from the coordinates
      // without the reference, then compares at it; here textureLod(s, vecN(coord, ref), level)
      // with that level (images.h: both end in sampleCompare with the same arguments).
      const uint32_t opMask = in.w.size() > (shadow ? 5u : 4u) ? in.w[shadow ? 5 : 4] : 0u;
      if (opMask != 0 && (shadow || opMask != ImageOperandsBiasMask)) no("texture() operands other than a bias");
      if (!ri.sampled || ri.type.rfind("sampler", 0) != 0) no("texture() on an integer sampler");
      const std::string base = shadow ? ri.type.substr(0, ri.type.size() - 6) : ri.type;
      const std::string K = base == "sampler2D"        ? "Tex2D"
                            : base == "sampler2DArray" ? "Tex2DArray"
                            : base == "sampler3D"      ? "Tex3D"
                                                       : "TexCube";
      if (K == "TexCube" && base != "samplerCube") no("this sampler type");
      const uint32_t gn = (K == "Tex2D" || K == "Tex2DArray") ? 2 : 3;
      const bool vy = var(id);
      const char* gv = gn == 2 ? "glm::vec2" : "glm::vec3";
      open("");
      std::string gx = std::string(gv) + "(", gy = gx;
      for (uint32_t k = 0; k < gn; ++k) {
        const std::string c = op(coord, k, Kind::F, vy);
        line(std::string(vy ? "const F" : "const float") + " dx" + std::to_string(k) + " = " +
             (vy ? "L::dfdx(" + c + ")" : "(" + c + " - " + c + ")") + ";");
        line(std::string(vy ? "const F" : "const float") + " dy" + std::to_string(k) + " = " +
             (vy ? "L::dfdy(" + c + ")" : "(" + c + " - " + c + ")") + ";");
        gx += (k ? ", " : "") + std::string("L::at(dx") + std::to_string(k) + ", l)";
        gy += (k ? ", " : "") + std::string("L::at(dy") + std::to_string(k) + ", l)";
      }
      gx += ")";
      gy += ")";
      std::string lod = G + "gradientLod<::squall::rhi::TextureType::" + (K == "TexCube" ? "Cube" : K) + ">(*" + r +
                        ".b, " + gx + ", " + gy + ")";
      if (opMask == ImageOperandsBiasMask) lod = "(" + lod + " + " + laneOf(in.w[5], 0) + ")";
      if (shadow) {
        const uint32_t dims = K == "Tex2D" ? 2 : 3;  // the coordinate without the reference
        if (cn < dims) no("a shadow lookup's coordinate of too few components");
        std::string v = "glm::vec" + std::to_string(dims + 1) + "(";
        for (uint32_t c = 0; c < dims; ++c) v += laneOf(coord, c) + ", ";
        v += laneOf(in.w[4], 0) + ")";
        laneCall(id, mask, "glm::vec1(" + G + "textureLod(" + r + ", " + v + ", " + lod + "))", true);
      } else {
        laneCall(id, mask, G + "textureLod(" + r + ", " + laneVec(cn == 2 ? "glm::vec2" : "glm::vec3", coord, cn) +
                               ", " + lod + ")",
                 true);
      }
      close();
      return;
    }
    // OpImageSampleExplicitLod with Lod only (Grad, offsets: scalar).
    if (mask0 != ImageOperandsLodMask) no("textureLod operands other than the level (gradients, offsets)");
    const uint32_t lodId = in.w[5];
    if (var(id) && !var(lodId) && ri.sampled && ri.type.find("Cube") == std::string::npos &&
        ri.type.rfind("sampler", 0) == 0) {
      // The lanes' coordinates to the runtime in one call (lanes.h textureLodLanes).
      const std::string z = cn > 2 ? op(coord, 2, Kind::F, true) : "F{}";
      open("");
      line("F t[4];");
      line("::squall::cpu::lanes::textureLodLanes<N>(" + r + ", " + op(coord, 0, Kind::F, true) + ", " +
           op(coord, 1, Kind::F, true) + ", " + z + ", " + op(lodId, 0, Kind::F, false) + ", " + mask + ", t);");
      for (uint32_t c = 0; c < n; ++c) assign(id, c, "t[" + std::to_string(c) + "]", mask);
      close();
      return;
    }
    laneCall(id, mask,
             G + "textureLod(" + r + ", " + laneVec(cn == 2 ? "glm::vec2" : "glm::vec3", coord, cn) + ", " +
                 laneOf(in.w[5], 0) + ")",
             true);
  }

  // SignExtend / ZeroExtend (SPIR-V 1.4 signedness hints on integer texels) and nothing else:
  // the scalar translation's imageLoad/imageStore take the image's own signedness, as here.
  static bool onlySignedness(uint32_t operands) {
    return (operands & ~uint32_t(ImageOperandsSignExtendMask | ImageOperandsZeroExtendMask)) == 0;
  }

  void emitImageWrite(const Inst& in, const std::string& mask) {
    if (in.w.size() > 3 && !onlySignedness(in.w[3])) no("image write operands");
    const std::string r = resource(in.w[0]);
    const ResourceInfo& ri = declaredResources_.at(resources_.at(in.w[0]));
    if (ri.sampled) no("a write to a sampled image");
    const uint32_t coord = in.w[1], texel = in.w[2];
    const uint32_t cn = compsOf(coord);
    const Kind k = kindOfId(texel);
    const char* vt = k == Kind::F ? "glm::vec4" : k == Kind::I ? "glm::ivec4" : "glm::uvec4";
    if (compsOf(texel) != 4) no("an image write of fewer than 4 components");
    const bool vy = var(coord) || var(texel);
    const std::string e = "::squall::cpu::glsl::imageStore(" + r + ", " +
                          laneVec(cn == 2 ? "glm::ivec2" : "glm::ivec3", coord, cn) + ", " + laneVec(vt, texel, 4) +
                          ")";
    (void)vy;
    // A store runs for every lane of the mask (the scalar path stores once per invocation).
    open("for (int l = 0; l < N; ++l)");
    open("if (" + mask + "[l])");
    line("B.at(l);");
    line(e + ";");
    close();
    close();
  }

  // -- buffers ------------------------------------------------------------------------------
  struct Address {
    std::string base;                // std::byte* of the block
    std::vector<std::string> steps;  // statements moving `p` (lane `l`), null when out of bounds
    uint32_t leafType = 0;
    uint32_t matrixStride = 0;
  };
  uint32_t typeBytes(uint32_t t, uint32_t matrixStride) const {
    const Type& ty = types_.at(t);
    switch (ty.op) {
      case OpTypeBool:
      case OpTypeInt:
      case OpTypeFloat:
        return 4;
      case OpTypeVector:
        return 4 * ty.count;
      case OpTypeMatrix:
        return matrixStride * ty.count;
      case OpTypeArray:
        return dec(t, DecorationArrayStride) * ty.count;
      case OpTypeStruct: {
        uint32_t end = 0;
        for (uint32_t m = 0; m < ty.members.size(); ++m)
          end = std::max(end, memberDec(t, m, DecorationOffset) +
                                  typeBytes(ty.members[m], memberDec(t, m, DecorationMatrixStride)));
        return end;
      }
      default:
        no("a buffer member of this type");
    }
  }
  // The address an access chain names, as the scalar translation's block structs compute it
  // (shader.h): Offset, ArrayStride and MatrixStride from the module; a runtime array's element
  // checked as RuntimeArray::operator[], a fixed array's dynamic index as Strided::operator[]
  // (reported, and the access absorbed); vector components unchecked, as GLM's operator[].
  Address address(uint32_t ptr) {
    const Ptr& p = ptrs_.at(ptr);
    Address a;
    const auto& g = globals_.at(p.root);
    const StorageClass sc = g.second;
    if (sc == StorageClassPushConstant) {
      a.base = "pushBase";
    } else {
      a.base = "b.buffers[::squall::cpu::Bindings::slot(" + std::to_string(dec(p.root, DecorationDescriptorSet)) +
               ", " + std::to_string(dec(p.root, DecorationBinding)) + ")].data";
    }
    uint32_t t = types_.at(g.first).elem;
    uint32_t offset = 0;  // constant bytes not yet added to p
    auto flush = [&] {
      if (offset) a.steps.push_back("if (p) p += " + std::to_string(offset) + ";");
      offset = 0;
    };
    for (size_t i = 0; i < p.indices.size(); ++i) {
      const uint32_t x = p.indices[i];
      const bool constant = consts_.count(x) != 0;
      const Type& ty = types_.at(t);
      if (ty.op == OpTypeStruct) {
        const uint32_t m = constScalar(x);
        if (hasMember(t, m, DecorationRowMajor)) no("row-major matrices");
        offset += memberDec(t, m, DecorationOffset);
        a.matrixStride = memberDec(t, m, DecorationMatrixStride);
        t = ty.members[m];
      } else if (ty.op == OpTypeRuntimeArray) {
        flush();
        a.steps.push_back("if (p) p = ::squall::cpu::lanes::runtimeElement(p, size_t(" + laneOf(x, 0) + "), " +
                          std::to_string(dec(t, DecorationArrayStride)) + ", " +
                          std::to_string(typeBytes(ty.elem, a.matrixStride)) + ");");
        t = ty.elem;
      } else if (ty.op == OpTypeArray) {
        const uint32_t stride = dec(t, DecorationArrayStride);
        if (constant) {
          const uint32_t c = constScalar(x);
          if (c >= ty.count) no("a constant index outside its array");
          offset += c * stride;
        } else {
          flush();
          a.steps.push_back(
              "if (p) { const size_t i = size_t(" + laneOf(x, 0) + "); if (i >= " + std::to_string(ty.count) +
              ") { ::squall::cpu::detail::reportOutOfBounds(\"array\", p, i, " + std::to_string(ty.count) +
              "); p = nullptr; } else p += i * " + std::to_string(stride) + "; }");
        }
        t = ty.elem;
      } else if (ty.op == OpTypeMatrix || ty.op == OpTypeVector) {
        const uint32_t stride = ty.op == OpTypeMatrix ? a.matrixStride : 4;
        if (constant) {
          offset += constScalar(x) * stride;
        } else {
          flush();
          a.steps.push_back("if (p) p += size_t(" + laneOf(x, 0) + ") * " + std::to_string(stride) + ";");
        }
        t = ty.elem;
      } else {
        no("an access chain through this type");
      }
    }
    flush();
    a.leafType = t;
    const Type& leaf = types_.at(t);
    if (leaf.op == OpTypeMatrix && a.matrixStride == 0) no("a matrix without a stride");
    if (flatCount(t) == 0) no("a load or store of a struct or array");
    return a;
  }
  // Component c of a fragment input or output (through a constant component index at most), in
  // the batch (lanes.h FragmentBatch): an F lane vector (integers as their bits), or a mask.
  std::string fragmentSlot(uint32_t ptr, uint32_t c) const {
    const Ptr& p = ptrs_.at(ptr);
    const uint32_t root = p.root;
    const StorageClass sc = globals_.at(root).second;
    const uint32_t pointee = types_.at(globals_.at(root).first).elem;
    const Op top = types_.at(pointee).op;
    if (top != OpTypeVector && top != OpTypeFloat && top != OpTypeInt && top != OpTypeBool)
      no("a fragment input or output that is not a scalar or vector");
    if (p.indices.size() > 1 || (p.indices.size() == 1 && !consts_.count(p.indices[0])))
      no("a fragment input or output indexed at run time");
    const uint32_t k = (p.indices.empty() ? 0 : constScalar(p.indices[0])) + c;
    const BuiltIn bi = builtinOf(root);
    if (sc == StorageClassInput) {
      if (bi == BuiltInFragCoord) return "B.fragCoord[" + std::to_string(k) + "]";
      if (bi == BuiltInFrontFacing) return "B.front";
      if (bi == BuiltInHelperInvocation) return "B.helper";
      if (bi != BuiltInMax) no("fragment built-in " + std::to_string(bi));
      const uint32_t loc = dec(root, DecorationLocation);
      if (loc >= 16 || k >= 4) no("a fragment input location past 15");
      return "B.in[" + std::to_string(loc) + "][" + std::to_string(k) + "]";
    }
    if (bi == BuiltInFragDepth) return "B.depth";
    if (bi != BuiltInMax) no("fragment output built-in " + std::to_string(bi));
    if (!has(root, DecorationLocation) || has(root, DecorationComponent) || has(root, DecorationIndex))
      no("a fragment output without a location of its own (Component, Index)");
    const uint32_t loc = dec(root, DecorationLocation);
    if (loc >= 8 || k >= 4) no("a fragment output location past 7");
    return "B.out[" + std::to_string(loc) + "][" + std::to_string(k) + "]";
  }

  // The byte offset of flattened component c of the leaf.
  uint32_t componentOffset(const Address& a, uint32_t c) const {
    const Type& leaf = types_.at(a.leafType);
    if (leaf.op == OpTypeMatrix) {
      const uint32_t rows = flatCount(leaf.elem);
      return (c / rows) * a.matrixStride + (c % rows) * 4;
    }
    return 4 * c;
  }
  // The statements that set `std::byte* p` for lane l (null: out of bounds).
  std::string pointerFor(const Address& a) const {
    std::string s = "std::byte* p = " + a.base + ";";
    for (auto& st : a.steps) s += " " + st;
    return s;
  }
  static const char* scalarType(Kind k) {
    return k == Kind::F ? "float" : k == Kind::I ? "int32_t" : k == Kind::U ? "uint32_t" : "uint32_t";
  }

  void emitLoad(const Inst& in, const std::string& mask) {
    const uint32_t id = in.w[1];
    if (!values_.count(id)) return;  // a resource handle
    const uint32_t root = ptrs_.at(in.w[2]).root;
    if (locals_.count(root)) return emitLocalLoad(in, mask);
    const StorageClass sc = globals_.at(root).second;
    const Value& v = values_.at(id);
    if (fragment_ && (sc == StorageClassInput || sc == StorageClassOutput)) {
      for (uint32_t c = 0; c < v.comps; ++c) {
        std::string e = fragmentSlot(in.w[2], c);
        if (v.kind == Kind::U)
          e = "L::asU(" + e + ")";
        else if (v.kind == Kind::I)
          e = "L::asI(" + e + ")";
        assign(id, c, e, mask);
      }
      return;
    }
    if (sc == StorageClassInput) {
      const BuiltIn bi = builtinOf(root);
      const Ptr& p = ptrs_.at(in.w[2]);
      uint32_t first = 0;
      if (!p.indices.empty()) first = constScalar(p.indices[0]);
      for (uint32_t c = 0; c < v.comps; ++c) {
        const std::string k = std::to_string(first + c);
        std::string e;
        switch (bi) {
          case BuiltInGlobalInvocationId:
            e = "B.gid[" + k + "]";
            break;
          case BuiltInLocalInvocationId:
            e = "B.lid[" + k + "]";
            break;
          case BuiltInLocalInvocationIndex:
            e = "B.lidx";
            break;
          case BuiltInWorkgroupId:
            e = "B.group[" + k + "]";
            break;
          case BuiltInNumWorkgroups:
            e = "B.groups[" + k + "]";
            break;
          case BuiltInWorkgroupSize:
            e = "B.size[" + k + "]";
            break;
          default:
            no("this built-in");
        }
        if (v.kind == Kind::I) e = var(id) ? "L::bcI(" + e + ")" : "int32_t(" + e + ")";
        assign(id, c, e, mask);
      }
      return;
    }
    const Address a = address(in.w[2]);
    const bool vy = var(id);
    if (!vy) {  // uniform buffer or push constant at a uniform address: once
      open("");
      line("const int l = 0;");
      line(pointerFor(a));
      for (uint32_t c = 0; c < v.comps; ++c) {
        line(std::string(scalarType(v.kind)) + " x" + std::to_string(c) + " = 0;");
        line("if (p) std::memcpy(&x" + std::to_string(c) + ", p + " + std::to_string(componentOffset(a, c)) + ", 4);");
        line(name(id, c) + " = " + (v.kind == Kind::B ? "x" + std::to_string(c) + " != 0" : "x" + std::to_string(c)) +
             ";");
      }
      close();
      return;
    }
    if (v.kind == Kind::B) no("a bool in a buffer");
    open("for (int l = 0; l < N; ++l)");
    open("if (" + mask + "[l])");
    line("B.at(l);");
    line(pointerFor(a));
    for (uint32_t c = 0; c < v.comps; ++c) {
      line(std::string(scalarType(v.kind)) + " x" + std::to_string(c) + " = 0;");
      line("if (p) std::memcpy(&x" + std::to_string(c) + ", p + " + std::to_string(componentOffset(a, c)) + ", 4);");
      line(name(id, c) + "[l] = x" + std::to_string(c) + ";");
    }
    close();
    close();
  }

  void emitStore(const Inst& in, const std::string& mask) {
    const uint32_t ptr = in.w[0], value = in.w[1];
    if (!ptrs_.count(ptr)) no("a store through a pointer that is not a variable's");
    if (locals_.count(ptrs_.at(ptr).root)) return emitLocalStore(in, mask);
    const StorageClass sc = storageOf(ptr);
    if (fragment_ && sc == StorageClassOutput) {  // an output: this lane's value, under the mask
      const Kind k = kindOfId(value);
      if (k == Kind::B) no("a bool output");
      for (uint32_t c = 0; c < compsOf(value); ++c) {
        const std::string slot = fragmentSlot(ptr, c);
        std::string x = op(value, c, k, true);
        if (k != Kind::F) x = "L::asF(" + x + ")";
        line(slot + " = L::sel(" + mask + ", " + x + ", " + slot + ");");
      }
      return;
    }
    if (!(sc == StorageClassStorageBuffer || (sc == StorageClassUniform && isBufferBlock(ptrs_.at(ptr).root))))
      no(sc == StorageClassWorkgroup ? "shared memory" : "a store to storage class " + std::to_string(sc));
    const Address a = address(ptr);
    const Kind k = kindOfId(value);
    if (k == Kind::B) no("a bool in a buffer");
    const Kind leafKind = kindOf(a.leafType);
    open("for (int l = 0; l < N; ++l)");
    // a helper lane's stores have no effect (Vulkan spec, "Helper Invocations"), as the scalar
    // translation's `if (!gl_HelperInvocation)` guard
    open(fragment_ ? "if (" + mask + "[l] && !B.helper[l])" : "if (" + mask + "[l])");
    line("B.at(l);");
    line(pointerFor(a));
    open("if (p)");
    for (uint32_t c = 0; c < compsOf(value); ++c) {
      line("const " + std::string(scalarType(leafKind)) + " x" + std::to_string(c) + " = " + scalarType(leafKind) +
           "(" + laneOf(value, c) + ");");
      line("std::memcpy(p + " + std::to_string(componentOffset(a, c)) + ", &x" + std::to_string(c) + ", 4);");
    }
    close();
    close();
    close();
  }

  // -- function variables left after SSA: lane storage -----------------------------------------
  // A variable's value flattened to 32-bit slots (vectors and matrices column by column, arrays
  // element by element, structs member by member), each slot a U lane vector holding each
  // lane's bits (floats as their bits, bools as the lane mask's all-ones or zero); declared
  // `U lv<id>[slots]`, zero or the initializer's constant at the start. A store writes the
  // lanes of its mask; an index uniform over the batch is one slot for every lane, a varying
  // one a slot per lane. An index past its array, vector or matrix reads and writes the last
  // element (SPIR-V leaves it undefined; the clamp keeps the C++ in bounds).
  uint32_t slotCount(uint32_t typeId) const {
    const Type& t = types_.at(typeId);
    switch (t.op) {
      case OpTypeArray:
        return t.count * slotCount(t.elem);
      case OpTypeStruct: {
        uint32_t n = 0;
        for (uint32_t m : t.members) n += slotCount(m);
        return n;
      }
      default:
        if (const uint32_t n = flatCount(typeId)) return n;
        no("a function variable of a type lane storage does not hold (" + std::to_string(t.op) + ")");
    }
  }
  // The slots' kinds in order.
  void slotKinds(uint32_t typeId, std::vector<Kind>& out) const {
    const Type& t = types_.at(typeId);
    if (t.op == OpTypeArray) {
      for (uint32_t i = 0; i < t.count; ++i) slotKinds(t.elem, out);
    } else if (t.op == OpTypeStruct) {
      for (uint32_t m : t.members) slotKinds(m, out);
    } else {
      out.insert(out.end(), flatCount(typeId), kindOf(typeId));
    }
  }
  // The first slot an access chain names: `uniformPart` (a scalar expression over uniform and
  // constant indices) plus, where an index is varying, `lanePart` (an expression in lane l).
  struct LocalAddress {
    std::string uniformPart = "0u", lanePart;
    uint32_t leafType = 0;
  };
  LocalAddress localAddress(uint32_t ptr) const {
    const Ptr& p = ptrs_.at(ptr);
    LocalAddress a;
    uint32_t t = locals_.at(p.root).type, constant = 0;
    for (uint32_t x : p.indices) {
      const Type& ty = types_.at(t);
      uint32_t stride = 0, count = 0, elem = 0;
      if (ty.op == OpTypeStruct) {
        const uint32_t m = constScalar(x);
        if (m >= ty.members.size()) no("a struct member past the struct's");
        for (uint32_t k = 0; k < m; ++k) constant += slotCount(ty.members[k]);
        t = ty.members[m];
        continue;
      }
      if (ty.op == OpTypeArray || ty.op == OpTypeVector || ty.op == OpTypeMatrix) {
        elem = ty.elem;
        stride = slotCount(elem);
        count = ty.count;
      } else {
        no("an access chain through this type");
      }
      if (consts_.count(x)) {
        constant += std::min(constScalar(x), count - 1) * stride;
      } else {
        const std::string i = "std::min<uint32_t>(uint32_t(" + (var(x) ? laneOf(x, 0) : op(x, 0, kindOfId(x), false)) +
                              "), " + std::to_string(count - 1) + "u) * " + std::to_string(stride) + "u";
        std::string& part = var(x) ? a.lanePart : a.uniformPart;
        part = part.empty() ? i : part + " + " + i;
      }
      t = elem;
    }
    a.uniformPart += " + " + std::to_string(constant) + "u";
    a.leafType = t;
    return a;
  }
  // A lane vector of kind k <-> its bits (U).
  static std::string toBits(Kind k, const std::string& e) {
    return k == Kind::F ? "L::asU(" + e + ")" : k == Kind::U ? e : "L::bcU(" + e + ")";
  }
  static std::string fromBits(Kind k, const std::string& e) {
    return k == Kind::F ? "L::asF(" + e + ")" : k == Kind::U ? e : "L::bcI(" + e + ")";
  }

  void emitLocalLoad(const Inst& in, const std::string& mask) {
    const uint32_t id = in.w[1];
    const Value& v = values_.at(id);
    const LocalAddress a = localAddress(in.w[2]);
    const uint32_t root = ptrs_.at(in.w[2]).root;
    const std::string lv = "lv" + std::to_string(root);
    open("");
    line("const uint32_t o = " + a.uniformPart + ";");
    const bool table = locals_.at(root).table;
    if (a.lanePart.empty()) {  // one slot for every lane
      for (uint32_t c = 0; c < v.comps; ++c) {
        const std::string x = lv + "[o + " + std::to_string(c) + "u]";
        if (!table) {
          assign(id, c, fromBits(v.kind, x), mask);
          continue;
        }
        // a table's element: a scalar (broadcast where the result is varying all the same)
        const std::string e = v.kind == Kind::F   ? "std::bit_cast<float>(" + x + ")"
                              : v.kind == Kind::I ? "int32_t(" + x + ")"
                              : v.kind == Kind::B ? "(" + x + " != 0u)"
                                                  : x;
        const char* bc = v.kind == Kind::F   ? "L::bcF("
                         : v.kind == Kind::B ? "L::bm("
                         : v.kind == Kind::I ? "L::bcI("
                                             : "L::bcU(";
        assign(id, c, var(id) ? bc + e + ")" : e, mask);
      }
    } else {  // a slot per lane: a table's element, or that lane's lane of lane storage
      const std::string lane = table ? "" : "[l]";
      for (uint32_t c = 0; c < v.comps; ++c) line("U t" + std::to_string(c) + "{};");
      open("for (int l = 0; l < N; ++l)");
      line("const uint32_t ol = o + " + a.lanePart + ";");
      for (uint32_t c = 0; c < v.comps; ++c)
        line("t" + std::to_string(c) + "[l] = " + lv + "[ol + " + std::to_string(c) + "u]" + lane + ";");
      close();
      for (uint32_t c = 0; c < v.comps; ++c) assign(id, c, fromBits(v.kind, "t" + std::to_string(c)), mask);
    }
    close();
  }

  void emitLocalStore(const Inst& in, const std::string& mask) {
    const uint32_t ptr = in.w[0], value = in.w[1];
    const LocalAddress a = localAddress(ptr);
    const std::string lv = "lv" + std::to_string(ptrs_.at(ptr).root);
    std::vector<std::string> bits;  // the value's slots as U lane vectors
    if (consts_.count(value) && flatCount(constType_.at(value)) == 0) {
      // a constant array or struct stored whole (how glslang initialises a constant array
      // indexed at run time): its flattened constants
      std::vector<Kind> kinds;
      slotKinds(a.leafType, kinds);
      const auto& c = consts_.at(value);
      if (c.size() != kinds.size()) no("a constant composite of another shape than its variable");
      for (size_t k = 0; k < c.size(); ++k)
        bits.push_back("L::bcU(" + std::to_string(kinds[k] == Kind::B ? (c[k] ? ~0u : 0u) : c[k]) + "u)");
    } else {
      const Kind k = kindOfId(value);
      if (flatCount(a.leafType) != compsOf(value)) no("a store of a struct or array value");
      for (uint32_t c = 0; c < compsOf(value); ++c) bits.push_back(toBits(k, op(value, c, k, true)));
    }
    open("");
    line("const uint32_t o = " + a.uniformPart + ";");
    for (size_t c = 0; c < bits.size(); ++c) line("const U x" + std::to_string(c) + " = " + bits[c] + ";");
    if (a.lanePart.empty()) {
      for (size_t c = 0; c < bits.size(); ++c) {
        const std::string slot = lv + "[o + " + std::to_string(c) + "u]";
        line(slot + " = L::sel(" + mask + ", x" + std::to_string(c) + ", " + slot + ");");
      }
    } else {
      open("for (int l = 0; l < N; ++l)");
      open("if (" + mask + "[l])");
      line("const uint32_t ol = o + " + a.lanePart + ";");
      for (size_t c = 0; c < bits.size(); ++c)
        line(lv + "[ol + " + std::to_string(c) + "u][l] = x" + std::to_string(c) + "[l];");
      close();
      close();
    }
    close();
  }

  // -- the whole function -------------------------------------------------------------------
  std::string emit() {
    indent_ = 2;
    std::ostringstream body;
    std::swap(out_, body);
    line(fragment_ ? "mk0 = B.live;" : "mk0 = L::first(count);");
    line("alive = mk0;");
    emitBlocks(blocks_[0].label, Ctx{0, nullptr, false, "mk0", "alive"}, 0);
    std::swap(out_, body);

    std::ostringstream s;
    s << "// Lane-wide code (squall's lane emitter, backends/cpu/translate/lanes.cpp): N invocations at once.\n";
    // (-Wpsabi for the rest of the file: 64-byte lane vectors on a baseline x86-64 build, reported
    // where the templates are instantiated, at the end of the file; every lane op is inlined.)
    s << "#pragma GCC diagnostic ignored \"-Wpsabi\"\n";
    s << "#pragma GCC diagnostic push\n";
    s << "#pragma GCC diagnostic ignored \"-Wunused-label\"\n";
    s << "#pragma GCC diagnostic ignored \"-Wunused-variable\"\n";
    s << "#pragma GCC diagnostic ignored \"-Wunused-but-set-variable\"\n";
    s << "struct SquallLanes\n{\n";
    s << "  template <int N>\n";
    if (fragment_)
      s << "  static void fragment(const ::squall::cpu::Bindings& b, ::squall::cpu::lanes::FragmentBatch<N>& B)\n  {\n";
    else
      s << "  static void compute(const ::squall::cpu::Bindings& b, glm::uvec3 group, glm::uvec3 groups, glm::uvec3 "
           "size, "
           "uint32_t first, uint32_t count)\n  {\n";
    s << "    using L = ::squall::cpu::lanes::Ops<N>;\n";
    s << "    using F = typename L::F;\n    using I = typename L::I;\n    using U = typename L::U;\n    using M = "
         "typename L::M;\n";
    if (!fragment_) s << "    const ::squall::cpu::lanes::ComputeBatch<N> B(group, groups, size, first);\n";
    s << "    std::byte* const pushBase = const_cast<std::byte*>(b.pushData);\n";
    for (auto& [root, ri] : declaredResources_)
      s << "    const ::squall::cpu::glsl::" << ri.type << " r" << root << "(&b.textures[" << ri.slot << "]);\n";
    for (auto& [id, v] : values_)
      for (uint32_t c = 0; c < v.comps; ++c) s << "    " << ctype(v.kind, var(id)) << " " << name(id, c) << "{};\n";
    for (auto& [id, l] : locals_) {
      std::vector<Kind> kinds;
      slotKinds(l.type, kinds);
      std::vector<uint32_t> init(kinds.size(), 0u);
      if (l.init) {
        const auto it = consts_.find(l.init);
        if (it == consts_.end() || it->second.size() != kinds.size()) no("a function variable's initializer");
        for (size_t k = 0; k < kinds.size(); ++k)
          init[k] = kinds[k] == Kind::B ? (it->second[k] ? ~0u : 0u) : it->second[k];
      }
      if (l.table) {
        s << "    static constexpr uint32_t lv" << id << "[" << kinds.size() << "] = {";
        for (size_t k = 0; k < kinds.size(); ++k) s << (k ? ", " : "") << init[k] << "u";
        s << "};\n";
        continue;
      }
      s << "    U lv" << id << "[" << kinds.size() << "]{};\n";
      for (size_t k = 0; k < kinds.size() && l.init; ++k)
        s << "    lv" << id << "[" << k << "] = L::bcU(" << init[k] << "u);\n";
    }
    s << "    M alive{};\n";
    for (int m = 0; m < masks_; ++m) s << "    M mk" << m << "{};\n";
    s << body.str();
    s << "  }\n};\n";
    s << "#pragma GCC diagnostic pop\n";
    if (fragment_)
      s << "const ::squall::cpu::LaneEntries kLanes{nullptr, nullptr, &SquallLanes::fragment<8>, "
           "&SquallLanes::fragment<16>};\n";
    else
      s << "const ::squall::cpu::LaneEntries kLanes{&SquallLanes::compute<8>, &SquallLanes::compute<16>};\n";
    return s.str();
  }

  // -- state ----------------------------------------------------------------------------------
  uint32_t bound_ = 0, glsl_ = 0, entry_ = 0;
  ExecutionModel model_ = ExecutionModelMax;
  bool fragment_ = false;
  std::unordered_map<uint32_t, Type> types_;
  std::unordered_map<uint32_t, std::vector<uint32_t>> consts_;
  std::unordered_map<uint32_t, uint32_t> constType_;
  std::unordered_map<uint32_t, std::map<Decoration, uint32_t>> decor_;
  std::map<std::pair<uint32_t, uint32_t>, std::map<Decoration, uint32_t>> memberDecor_;
  std::map<uint32_t, std::pair<uint32_t, StorageClass>> globals_;  // id -> (pointer type, storage)
  struct Local {
    uint32_t type = 0;  // the pointee
    uint32_t init = 0;  // a constant initializer, or 0
    bool table = false;  // initialised and never stored to: one scalar copy for every lane
  };
  std::map<uint32_t, Local> locals_;  // function variables left after SSA
  std::vector<Block> blocks_;
  std::unordered_map<uint32_t, size_t> blockIndex_;
  std::vector<std::vector<size_t>> preds_;
  std::vector<int> idom_;
  std::vector<bool> reachable_;
  std::map<size_t, std::vector<bool>> construct_;
  std::set<size_t> divergentLoops_;
  std::map<uint32_t, Value> values_;
  std::unordered_map<uint32_t, Ptr> ptrs_;
  std::unordered_map<uint32_t, uint32_t> resources_;  // loaded handle -> variable
  std::map<uint32_t, ResourceInfo> declaredResources_;
  std::set<uint32_t> varying_, blended_, emitted_;
  std::ostringstream out_;
  int indent_ = 0;
  int masks_ = 1;  // mk0: the batch
};

}  // namespace

LaneCode emitLanes(const std::vector<uint32_t>& words) {
  LaneCode out;
  try {
    // Quick refusals before the optimizer (cheap, and named as the source has them).
    for (size_t i = 5; i < words.size();) {
      const uint32_t count = words[i] >> 16;
      const Op op = Op(words[i] & 0xffffu);
      if (count == 0) no("a malformed module");
      if (op == OpControlBarrier) no("barrier() (OpControlBarrier)");
      if (op >= OpAtomicLoad && op <= OpAtomicXor) no("atomics");
      if (op == OpEntryPoint && ExecutionModel(words[i + 1]) != ExecutionModelGLCompute &&
          ExecutionModel(words[i + 1]) != ExecutionModelFragment)
        no("the lane path covers compute and fragment shaders (this module's stage runs scalar)");
      if (op == OpDemoteToHelperInvocation) no("demote (OpDemoteToHelperInvocation)");
      i += count;
    }
    // Normalise: every call inlined into the entry point, function variables as SSA values.
    spvtools::Optimizer opt(SPV_ENV_VULKAN_1_2);
    std::string optError;
    opt.SetMessageConsumer([&](spv_message_level_t level, const char*, const spv_position_t&, const char* m) {
      if (level <= SPV_MSG_ERROR) optError += m;
    });
    // (None of these passes folds or reorders arithmetic: the values are the source's.)
    opt.RegisterPass(spvtools::CreateMergeReturnPass())  // the inliner needs one return per function
        .RegisterPass(spvtools::CreateInlineExhaustivePass())
        .RegisterPass(spvtools::CreateEliminateDeadFunctionsPass())
        .RegisterPass(spvtools::CreatePrivateToLocalPass())
        .RegisterPass(spvtools::CreateScalarReplacementPass(0))
        .RegisterPass(spvtools::CreateLocalAccessChainConvertPass())  // v.x of a local: extract/insert
        .RegisterPass(spvtools::CreateLocalSingleStoreElimPass())
        .RegisterPass(spvtools::CreateSSARewritePass())
        .RegisterPass(spvtools::CreateAggressiveDCEPass());
    std::vector<uint32_t> normal;
    spvtools::OptimizerOptions options;
    options.set_run_validator(false);
    if (!opt.Run(words.data(), words.size(), &normal, options)) no("the SPIR-V optimizer failed: " + optError);
    Emitter e(normal);
    out.code = e.run();
  } catch (const Unhandled& u) {
    out.code.clear();
    out.scalarReason = u.why;
  }
  return out;
}

}  // namespace squall::cpu::translate
