// ast_dump.cpp: one line per node, `kind details @line:col`.
#include "compiler/parse/ast_dump.h"

#include <cstdio>

namespace csgc {
namespace {

const char *binaryOpSpelling(ast::BinaryOp op) {
  using B = ast::BinaryOp;
  switch (op) {
  case B::Add: return "+";
  case B::Sub: return "-";
  case B::Mul: return "*";
  case B::Div: return "/";
  case B::Mod: return "%";
  case B::Lt: return "<";
  case B::Le: return "<=";
  case B::Gt: return ">";
  case B::Ge: return ">=";
  case B::Eq: return "==";
  case B::Ne: return "!=";
  case B::And: return "&&";
  case B::Or: return "||";
  }
  return "?";
}

const char *unaryOpSpelling(ast::UnaryOp op) {
  switch (op) {
  case ast::UnaryOp::Neg: return "-";
  case ast::UnaryOp::Plus: return "+";
  case ast::UnaryOp::Not: return "!";
  }
  return "?";
}

const char *modifierSpelling(ast::Modifier m) {
  switch (m) {
  case ast::Modifier::None: return "";
  case ast::Modifier::Root: return "!";
  case ast::Modifier::Highlight: return "#";
  case ast::Modifier::Background: return "%";
  case ast::Modifier::Disable: return "*";
  }
  return "";
}

// A string value written back as a literal, so control characters stay on
// one line.
std::string quoted(const std::string &value) {
  std::string out = "\"";
  for (char c : value) {
    switch (c) {
    case '"': out += "\\\""; break;
    case '\\': out += "\\\\"; break;
    case '\n': out += "\\n"; break;
    case '\t': out += "\\t"; break;
    case '\r': out += "\\r"; break;
    default:
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
        char hex[8];
        std::snprintf(hex, sizeof hex, "\\x%02x", static_cast<unsigned char>(c));
        out += hex;
      } else {
        out += c;
      }
    }
  }
  return out + "\"";
}

class Dumper {
public:
  std::string out;

  void stmt(const ast::Stmt &s, int depth) {
    switch (s.kind) {
    case ast::StmtKind::Empty:
      line(depth, "empty", s.range);
      break;
    case ast::StmtKind::Assignment:
      line(depth, "assign " + s.name, s.range);
      if (s.value)
        expr(*s.value, depth + 1);
      break;
    case ast::StmtKind::Node:
      line(depth, std::string("node ") + modifierSpelling(s.modifier) + s.name, s.range);
      args(s.args, depth + 1);
      for (const auto &child : s.children)
        stmt(*child, depth + 1);
      break;
    }
  }

private:
  void line(int depth, const std::string &text, SourceRange at) {
    out.append(static_cast<size_t>(depth) * 2, ' ');
    out += text;
    out += " @" + std::to_string(at.line) + ":" + std::to_string(at.col) + "\n";
  }

  void args(const std::vector<ast::Arg> &list, int depth) {
    for (const auto &a : list) {
      if (a.name.empty())
        line(depth, "arg", a.range);
      else
        line(depth, "arg " + a.name, a.nameRange);
      if (a.value)
        expr(*a.value, depth + 1);
    }
  }

  void expr(const ast::Expr &e, int depth) {
    using K = ast::ExprKind;
    switch (e.kind) {
    case K::Number: line(depth, "number " + e.text, e.range); break;
    case K::Bool: line(depth, e.boolean ? "bool true" : "bool false", e.range); break;
    case K::Undef: line(depth, "undef", e.range); break;
    case K::String: line(depth, "string " + quoted(e.text), e.range); break;
    case K::Name: line(depth, "name " + e.text, e.range); break;
    case K::Vector: line(depth, "vector", e.range); break;
    case K::Call: line(depth, "call " + e.text, e.range); break;
    case K::Unary: line(depth, std::string("unary ") + unaryOpSpelling(e.unaryOp), e.range); break;
    case K::Binary: line(depth, std::string("binary ") + binaryOpSpelling(e.binaryOp), e.range); break;
    case K::Ternary: line(depth, "ternary", e.range); break;
    case K::Index: line(depth, "index", e.range); break;
    case K::Error: line(depth, "error", e.range); break;
    }
    args(e.args, depth + 1);
    for (const auto &operand : e.operands)
      if (operand)
        expr(*operand, depth + 1);
  }
};

} // namespace

std::string dumpAst(const ast::File &file) {
  Dumper d;
  for (const auto &s : file.statements)
    d.stmt(*s, 0);
  return d.out;
}

} // namespace csgc
