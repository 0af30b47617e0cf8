// The shared C-like emitter every textual backend is built on. It owns
// precedence and parenthesisation, temporaries, names and indentation; a
// target supplies a Dialect (type names, literal syntax, intrinsic names,
// reserved words).
//
// One kernel = straight-line code computing a list of outputs from named
// inputs. The emitter first counts, over the nodes the outputs reach, how
// often each node is used: a node used once is inlined into its user, a node
// used twice or more becomes `const T tN = ...;` (so the kernel text has one
// line per shared value, and the paper's "lines of a = b op c" measure is the
// kernel's line count). Constants are always inlined.
#pragma once

#include "ir/graph.hpp"

#include <functional>
#include <map>
#include <ostream>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace shapes::back {

struct Dialect {
    std::string scalar;                           // "float", "double", "Interval"
    std::string const_decl;                       // "const float", "const double", "const Interval"
    std::function<std::string(double)> literal;   // a literal in expression position
    std::function<std::string(ir::Op)> intrinsic; // call name for unary/binary math ops
    bool powi_call = false; // emit Powi as powi(x, k) instead of a product chain
    std::set<std::string> reserved;
    // Interval code only: the centred-form type template ("shapes::Poly",
    // runtime/include/shapes/poly.hpp). Where it is set, every polynomial
    // subexpression of one input in which the input occurs more than once
    // (of degree at most 8) is computed as a centred form, from the input's
    // seed Poly<1> (temporaries are `auto`: each value's degree bound is in
    // its type, as the operations derive it; powers are powi<k>(x)), and
    // converted with range() where a non-polynomial operation or an output
    // uses it. Empty: plain expressions.
    std::string taylor = {};
};

// Call names for the math opcodes: `prefix` + the opcode's printed form
// ("sin", "powi", ...), with `atan2` naming Atan2 (GLSL calls it atan).
std::function<std::string(ir::Op)> math_names(std::string prefix, std::string atan2);

// A name safe in the dialect: identifiers that are reserved words get a
// trailing underscore.
std::string safe_name(const Dialect& d, const std::string& name);

// Shortest decimal that reads back as the same double (std::to_chars), with a
// '.' or exponent so it is a floating literal in every C-like language.
std::string double_literal(double v);
// The same for a value rounded to float (GPU targets).
std::string float_literal(double v);

struct KernelOutput {
    std::string lvalue;  // e.g. "P.x", "J[0][2]"
    ir::NodeId node;     // kNoNode: write zero
    bool negate = false; // store -node (used for -dF2 columns of the Jacobian)
};

class KernelEmitter {
  public:
    KernelEmitter(const ir::Graph& g, const Dialect& d) : g_(g), d_(d) {}
    // Const nodes printed as these expressions instead of their literal (a
    // kernel template's parameters, see ir::KernelTemplate).
    void set_params(std::map<ir::NodeId, std::string> params) { params_ = std::move(params); }
    // `inputs[k]` names Var k. Writes statements at `indent` spaces. Returns
    // the number of lines written.
    int emit(std::ostream& os, const std::vector<std::string>& inputs,
             const std::vector<KernelOutput>& outputs, int indent);

  private:
    struct Expr {
        std::string text;
        int prec; // 1 additive, 2 multiplicative, 3 unary, 4 atom
    };
    // In the Taylor world (tw) names come from tname_ and input k is the
    // seed seed_[k]; see Dialect::taylor.
    Expr expr(ir::NodeId n, bool tw = false) const;
    std::string operand(ir::NodeId n, int min_prec, bool tw = false) const;
    Expr powi(const std::string& base, int k) const;

    const ir::Graph& g_;
    const Dialect& d_;
    std::vector<std::string> name_;  // temp or input name per node; empty = inline
    std::vector<std::string> tname_; // the same for Taylor-world temporaries
    std::vector<std::string> seed_;  // per input: its Taylor seed's name
    const std::vector<std::string>* inputs_ = nullptr;
    std::map<ir::NodeId, std::string> params_;
};

} // namespace shapes::back
