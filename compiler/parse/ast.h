// ast.h: the syntax tree the parser builds, exactly as written.
//
// Nothing here is evaluated or checked: names are unresolved, arguments are
// unbound. The checker (compiler/check) turns this into a tree of solids.
#pragma once

#include "compiler/source/source.h"

#include <memory>
#include <string>
#include <vector>

namespace csgc::ast {

struct Expr;
using ExprPtr = std::unique_ptr<Expr>;

enum class ExprKind {
  Number,   // number
  Bool,     // true / false
  Undef,    // undef
  String,   // "text"
  Name,     // ident
  Vector,   // [a, b, ...]
  Call,     // ident(args)
  Unary,    // -x, +x, !x
  Binary,   // x op y
  Ternary,  // c ? a : b
  Index,    // v[i]: operands[0] indexed by operands[1]
  Error,    // placeholder after a syntax error (never reaches the checker)
};

enum class UnaryOp { Neg, Plus, Not };
enum class BinaryOp {
  Add, Sub, Mul, Div, Mod,
  Lt, Le, Gt, Ge, Eq, Ne,
  And, Or,
};

struct Arg {
  std::string name;   // empty for a positional argument
  SourceRange nameRange;
  ExprPtr value;
  SourceRange range;  // the whole argument
};

struct Expr {
  ExprKind kind = ExprKind::Error;
  SourceRange range;
  double number = 0;          // Number (the decimal literal as written, rounded to double)
  std::string text;           // Number: the literal's spelling; String: its value; Name/Call: the name
  bool boolean = false;       // Bool
  UnaryOp unaryOp = UnaryOp::Neg;
  BinaryOp binaryOp = BinaryOp::Add;
  std::vector<ExprPtr> operands; // Unary: 1, Binary: 2, Ternary: 3, Vector: n
  std::vector<Arg> args;         // Call
};

struct Stmt;
using StmtPtr = std::unique_ptr<Stmt>;

enum class StmtKind { Assignment, Node, Empty };

// OpenSCAD's debug modifiers.
enum class Modifier { None, Root /* ! */, Highlight /* # */, Background /* % */, Disable /* * */ };

struct Stmt {
  StmtKind kind = StmtKind::Empty;
  SourceRange range;

  // Assignment: name = value;
  std::string name;
  SourceRange nameRange;
  ExprPtr value;

  // Node: [modifier] name(args) child-or-block
  Modifier modifier = Modifier::None;
  std::vector<Arg> args;
  std::vector<StmtPtr> children; // the single child statement or the block's statements
  bool hasBlock = false;         // children came from { ... }
};

struct File {
  SourcePtr source;
  std::vector<StmtPtr> statements;
};

} // namespace csgc::ast
