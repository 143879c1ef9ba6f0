// parser.cpp: recursive descent over grammar/csg.ebnf, with panic-mode
// recovery and bounded nesting.
#include "compiler/parse/parser.h"

#include "compiler/parse/lexer.h"

#include <string>

namespace csgc {
namespace {

using ast::Arg;
using ast::Expr;
using ast::ExprKind;
using ast::ExprPtr;
using ast::Stmt;
using ast::StmtKind;
using ast::StmtPtr;

constexpr const char *kNestingMessage = "nesting too deep (limit 256)";
static_assert(kMaxNesting == 256, "keep kNestingMessage in step");
constexpr const char *kTooLargeMessage = "file has too many statements and expressions (limit 2000000)";
static_assert(kMaxSyntaxNodes == 2'000'000, "keep kTooLargeMessage in step");

bool isModifier(TokenKind k) {
  return k == TokenKind::Bang || k == TokenKind::Hash || k == TokenKind::Percent ||
         k == TokenKind::Star;
}

ast::Modifier modifierOf(TokenKind k) {
  switch (k) {
  case TokenKind::Bang: return ast::Modifier::Root;
  case TokenKind::Hash: return ast::Modifier::Highlight;
  case TokenKind::Percent: return ast::Modifier::Background;
  case TokenKind::Star: return ast::Modifier::Disable;
  default: return ast::Modifier::None;
  }
}

// A range from the start of `first` to the end of `last`.
SourceRange span(SourceRange first, SourceRange last) {
  SourceRange r = first;
  if (last.end > r.end)
    r.end = last.end;
  return r;
}

class Parser {
public:
  Parser(const SourceBuffer &source, DiagnosticSink &diags)
      : source_(source), lexer_(source, diags), diags_(diags) {
    cur_ = lexer_.next();
  }

  std::vector<StmtPtr> parseFile();

private:
  // --- token stream ---------------------------------------------------------
  void advance() {
    if (stopped_) // the size limit ended the file here
      return;
    // Open brackets within the current statement, for synchronize().
    if (cur_.kind == TokenKind::LParen || cur_.kind == TokenKind::LBracket)
      ++parenDepth_;
    else if ((cur_.kind == TokenKind::RParen || cur_.kind == TokenKind::RBracket) && parenDepth_ > 0)
      --parenDepth_;
    prev_ = cur_;
    if (hasAhead_) {
      cur_ = ahead_;
      hasAhead_ = false;
    } else {
      cur_ = lexer_.next();
    }
    ++consumed_;
  }
  const Token &peekNext() {
    if (!hasAhead_) {
      ahead_ = lexer_.next();
      hasAhead_ = true;
    }
    return ahead_;
  }
  bool check(TokenKind k) const { return cur_.kind == k; }
  bool match(TokenKind k) {
    if (!check(k))
      return false;
    advance();
    return true;
  }

  // --- diagnostics ----------------------------------------------------------
  // Report at `range` unless a report is already pending for this statement
  // (panic mode) or the token is a lexer error, which was reported already.
  // Returns whether anything was reported.
  bool errorAt(const Token &tok, const std::string &message) {
    if (panic_)
      return false;
    panic_ = true;
    if (tok.kind == TokenKind::Error)
      return false;
    diags_.error(tok.range, message);
    return true;
  }
  // A missing token is reported just after the previous one (where it
  // belongs), not at whatever follows on a later line.
  bool errorAfterPrevious(const std::string &message) {
    if (panic_)
      return false;
    if (cur_.kind == TokenKind::Error) {
      panic_ = true;
      return false;
    }
    panic_ = true;
    diags_.error(source_.rangeAt(prev_.range.end, prev_.range.end), message);
    return true;
  }
  // "expected ')'" and friends: add where the bracket was opened when that is
  // on another line, as clang does.
  void noteOpener(bool reported, const Token &opener) {
    if (reported && opener.range.line != cur_.range.line)
      diags_.note(opener.range, std::string("to match this ") + tokenKindName(opener.kind));
  }
  void synchronize();

  // --- nesting bound --------------------------------------------------------
  // Entering one more level of expression nesting at `at`; false (and one
  // report) when that crosses the limit.
  bool enterExpr(const Token &at) {
    if (exprDepth_ >= kMaxNesting) {
      errorAt(at, kNestingMessage);
      return false;
    }
    ++exprDepth_;
    return true;
  }
  struct ExprLevels {
    Parser &p;
    int levels = 0;
    ~ExprLevels() { p.exprDepth_ -= levels; }
  };

  // --- size bound -----------------------------------------------------------
  // One more statement or primary expression; past kMaxSyntaxNodes, one
  // report and the token stream ends here, so the rest is never read.
  bool countNode() {
    if (++syntaxNodes_ <= kMaxSyntaxNodes)
      return true;
    if (!stopped_) {
      diags_.error(cur_.range, kTooLargeMessage);
      stopped_ = true;
      hasAhead_ = false;
      cur_.kind = TokenKind::EndOfFile;
    }
    panic_ = true; // everything unfinished now ends at the cut: no cascade
    return false;
  }

  // --- grammar --------------------------------------------------------------
  void parseStatements(std::vector<StmtPtr> &out, bool inBlock);
  StmtPtr parseStatement();
  StmtPtr parseAssignment();
  StmtPtr parseNode();
  void parseChild(Stmt &node);
  void parseBlock(Stmt &node);
  bool parseArgs(std::vector<Arg> &args, const Token &open);
  ExprPtr parseExpr();
  ExprPtr parseTernary();
  ExprPtr parseBinary(int level);
  ExprPtr parseUnary();
  ExprPtr parsePostfix();
  ExprPtr parsePrimary();
  ExprPtr parseVector();

  ExprPtr errorExpr(SourceRange range) {
    auto e = std::make_unique<Expr>();
    e->kind = ExprKind::Error;
    e->range = range;
    return e;
  }

  const SourceBuffer &source_;
  Lexer lexer_;
  DiagnosticSink &diags_;
  Token cur_, prev_, ahead_;
  bool hasAhead_ = false;
  bool panic_ = false;
  uint64_t consumed_ = 0;
  int parenDepth_ = 0;
  int stmtDepth_ = 0;
  int exprDepth_ = 0;
  size_t syntaxNodes_ = 0;
  bool stopped_ = false;
};

// Skip the rest of a statement after a syntax error. It ends at a ';' or at
// the '}' that closes a block the statement opened; a '}' closing the
// enclosing block is left for it. A name followed by '(' or '=' that starts
// a line outside any bracket also starts a statement (a missing ';' must not
// swallow the next line). Reaching the end of the file stays in panic mode:
// the enclosing blocks' missing '}' would only be a cascade.
void Parser::synchronize() {
  int braces = 0;
  while (true) {
    switch (cur_.kind) {
    case TokenKind::EndOfFile:
      return;
    case TokenKind::Semi:
      if (braces == 0) {
        advance();
        panic_ = false;
        return;
      }
      break;
    case TokenKind::LBrace:
      ++braces;
      break;
    case TokenKind::RBrace:
      if (braces == 0) {
        panic_ = false;
        return;
      }
      if (--braces == 0) {
        advance();
        panic_ = false;
        return;
      }
      break;
    case TokenKind::Ident:
      if (braces == 0 && parenDepth_ == 0 && cur_.range.line > prev_.range.line) {
        const TokenKind next = peekNext().kind;
        if (next == TokenKind::LParen || next == TokenKind::Assign) {
          panic_ = false;
          return;
        }
      }
      break;
    default:
      break;
    }
    advance();
  }
}

/// file = { statement } ;
std::vector<StmtPtr> Parser::parseFile() {
  std::vector<StmtPtr> statements;
  parseStatements(statements, /*inBlock=*/false);
  return statements;
}

// The statement loop shared by the file and blocks: each statement is parsed,
// and after an error the rest of it is skipped.
void Parser::parseStatements(std::vector<StmtPtr> &out, bool inBlock) {
  while (!check(TokenKind::EndOfFile)) {
    if (check(TokenKind::RBrace)) {
      if (inBlock)
        return;
      errorAt(cur_, "unmatched '}'");
      advance();
      panic_ = false;
      continue;
    }
    const uint64_t before = consumed_;
    parenDepth_ = 0;
    if (StmtPtr s = parseStatement())
      out.push_back(std::move(s));
    if (panic_)
      synchronize();
    // Recovery must make progress whatever the input.
    if (consumed_ == before && !check(TokenKind::EndOfFile) && !check(TokenKind::RBrace))
      advance();
  }
}

/// statement = assignment | node | ";" ;
StmtPtr Parser::parseStatement() {
  if (!countNode())
    return nullptr;
  if (check(TokenKind::Semi)) {
    auto s = std::make_unique<Stmt>();
    s->kind = StmtKind::Empty;
    s->range = cur_.range;
    advance();
    return s;
  }
  if (check(TokenKind::Ident) && peekNext().kind == TokenKind::Assign)
    return parseAssignment();
  if (check(TokenKind::Ident) || isModifier(cur_.kind))
    return parseNode();
  errorAt(cur_, std::string("expected a node or an assignment, found ") + tokenKindName(cur_.kind));
  return nullptr;
}

/// assignment = ident "=" expr ";" ;
StmtPtr Parser::parseAssignment() {
  auto s = std::make_unique<Stmt>();
  s->kind = StmtKind::Assignment;
  s->name = std::string(cur_.text);
  s->nameRange = cur_.range;
  s->range = cur_.range;
  advance(); // name
  advance(); // '='
  s->value = parseExpr();
  if (panic_)
    return s;
  if (!match(TokenKind::Semi)) {
    errorAfterPrevious("expected ';' after assignment");
    return s;
  }
  s->range = span(s->range, prev_.range);
  return s;
}

/// node     = [ modifier ] ident "(" [ args ] ")" child ;
/// modifier = "!" | "#" | "%" | "*" ;
StmtPtr Parser::parseNode() {
  auto s = std::make_unique<Stmt>();
  s->kind = StmtKind::Node;
  s->range = cur_.range;
  if (isModifier(cur_.kind)) {
    const Token modifier = cur_;
    s->modifier = modifierOf(cur_.kind);
    advance();
    if (isModifier(cur_.kind)) {
      errorAt(cur_, "only one modifier is allowed before a node");
      return nullptr;
    }
    if (!check(TokenKind::Ident)) {
      errorAt(cur_, std::string("expected a node after modifier '") + std::string(modifier.text) + "'");
      return nullptr;
    }
  }
  const Token name = cur_;
  s->name = std::string(name.text);
  s->nameRange = name.range;
  advance();
  if (!check(TokenKind::LParen)) {
    errorAt(cur_, "expected '(' after node name '" + s->name + "'");
    return s;
  }
  const Token open = cur_;
  advance();
  if (!parseArgs(s->args, open))
    return s;
  parseChild(*s);
  s->range = span(s->range, prev_.range);
  return s;
}

/// child = ";" | node | block ;
void Parser::parseChild(Stmt &node) {
  if (match(TokenKind::Semi))
    return;
  const bool block = check(TokenKind::LBrace);
  if (!block && !check(TokenKind::Ident) && !isModifier(cur_.kind)) {
    errorAfterPrevious("expected ';' or a child after '" + node.name + "(...)'");
    return;
  }
  // Each child level is one level of statement nesting.
  if (stmtDepth_ >= kMaxNesting) {
    errorAt(cur_, kNestingMessage);
    return;
  }
  ++stmtDepth_;
  if (block) {
    parseBlock(node);
  } else if (StmtPtr child = parseNode()) {
    node.children.push_back(std::move(child));
  }
  --stmtDepth_;
}

/// block = "{" { statement } "}" ;
void Parser::parseBlock(Stmt &node) {
  const Token open = cur_;
  advance();
  node.hasBlock = true;
  parseStatements(node.children, /*inBlock=*/true);
  if (!match(TokenKind::RBrace)) {
    // Only the end of the file stops a block's statement loop otherwise.
    const bool reported = errorAt(cur_, "expected '}' to close the block of '" + node.name + "'");
    noteOpener(reported, open);
  }
}

/// args = arg { "," arg } [ "," ] ;
/// arg  = [ ident "=" ] expr ;
// Parses after the '(' up to and including the ')'; false after an error.
bool Parser::parseArgs(std::vector<Arg> &args, const Token &open) {
  if (match(TokenKind::RParen))
    return true;
  while (true) {
    Arg a;
    a.range = cur_.range;
    if (check(TokenKind::Ident) && peekNext().kind == TokenKind::Assign) {
      a.name = std::string(cur_.text);
      a.nameRange = cur_.range;
      advance();
      advance();
    }
    a.value = parseExpr();
    a.range = span(a.range, a.value->range);
    args.push_back(std::move(a));
    if (panic_)
      return false;
    if (match(TokenKind::Comma)) {
      if (match(TokenKind::RParen)) // trailing comma
        return true;
      continue;
    }
    if (match(TokenKind::RParen))
      return true;
    noteOpener(errorAt(cur_, "expected ')' to close argument list"), open);
    return false;
  }
}

/// expr = ternary ;
ExprPtr Parser::parseExpr() { return parseTernary(); }

/// ternary = logic_or [ "?" expr ":" ternary ] ;   (* right associative *)
ExprPtr Parser::parseTernary() {
  ExprPtr cond = parseBinary(0);
  if (panic_ || !check(TokenKind::Question))
    return cond;
  ExprLevels levels{*this};
  if (!enterExpr(cur_))
    return cond;
  ++levels.levels;
  advance(); // '?'
  auto e = std::make_unique<Expr>();
  e->kind = ExprKind::Ternary;
  e->range = cond->range;
  e->operands.push_back(std::move(cond));
  e->operands.push_back(parseExpr());
  if (panic_)
    return e;
  if (!match(TokenKind::Colon)) {
    errorAt(cur_, "expected ':' in conditional expression");
    return e;
  }
  e->operands.push_back(parseTernary());
  e->range = span(e->range, e->operands.back()->range);
  return e;
}

// The binary precedence levels, lowest first.
/// logic_or   = logic_and { "||" logic_and } ;
/// logic_and  = equality { "&&" equality } ;
/// equality   = comparison { ( "==" | "!=" ) comparison } ;
/// comparison = additive { ( "<" | "<=" | ">" | ">=" ) additive } ;
/// additive   = multiplicative { ( "+" | "-" ) multiplicative } ;
/// multiplicative = unary { ( "*" | "/" | "%" ) unary } ;
ExprPtr Parser::parseBinary(int level) {
  constexpr int kLevels = 6;
  if (level == kLevels)
    return parseUnary();
  auto opAt = [&](TokenKind k, ast::BinaryOp &op) {
    using B = ast::BinaryOp;
    switch (level) {
    case 0: if (k == TokenKind::PipePipe) { op = B::Or; return true; } return false;
    case 1: if (k == TokenKind::AmpAmp) { op = B::And; return true; } return false;
    case 2:
      if (k == TokenKind::EqualEqual) { op = B::Eq; return true; }
      if (k == TokenKind::BangEqual) { op = B::Ne; return true; }
      return false;
    case 3:
      if (k == TokenKind::Less) { op = B::Lt; return true; }
      if (k == TokenKind::LessEqual) { op = B::Le; return true; }
      if (k == TokenKind::Greater) { op = B::Gt; return true; }
      if (k == TokenKind::GreaterEqual) { op = B::Ge; return true; }
      return false;
    case 4:
      if (k == TokenKind::Plus) { op = B::Add; return true; }
      if (k == TokenKind::Minus) { op = B::Sub; return true; }
      return false;
    default:
      if (k == TokenKind::Star) { op = B::Mul; return true; }
      if (k == TokenKind::Slash) { op = B::Div; return true; }
      if (k == TokenKind::Percent) { op = B::Mod; return true; }
      return false;
    }
  };
  ExprPtr lhs = parseBinary(level + 1);
  // A left-associative chain builds a left-deep tree: each operator is one
  // more level of nesting, so a 10^6-term sum cannot overflow a later pass.
  ExprLevels levels{*this};
  ast::BinaryOp op;
  while (!panic_ && opAt(cur_.kind, op)) {
    if (!enterExpr(cur_))
      return lhs;
    ++levels.levels;
    advance();
    auto e = std::make_unique<Expr>();
    e->kind = ExprKind::Binary;
    e->binaryOp = op;
    e->range = lhs->range;
    e->operands.push_back(std::move(lhs));
    e->operands.push_back(parseBinary(level + 1));
    e->range = span(e->range, e->operands.back()->range);
    lhs = std::move(e);
  }
  return lhs;
}

/// unary = ( "-" | "+" | "!" ) unary | postfix ;
ExprPtr Parser::parseUnary() {
  ast::UnaryOp op;
  switch (cur_.kind) {
  case TokenKind::Minus: op = ast::UnaryOp::Neg; break;
  case TokenKind::Plus: op = ast::UnaryOp::Plus; break;
  case TokenKind::Bang: op = ast::UnaryOp::Not; break;
  default: return parsePostfix();
  }
  const Token opTok = cur_;
  ExprLevels levels{*this};
  if (!enterExpr(cur_))
    return errorExpr(cur_.range);
  ++levels.levels;
  advance();
  auto e = std::make_unique<Expr>();
  e->kind = ExprKind::Unary;
  e->unaryOp = op;
  e->range = opTok.range;
  e->operands.push_back(parseUnary());
  e->range = span(e->range, e->operands.back()->range);
  return e;
}

/// postfix = primary { "[" expr "]" } ;
ExprPtr Parser::parsePostfix() {
  ExprPtr e = parsePrimary();
  ExprLevels levels{*this};
  while (!panic_ && check(TokenKind::LBracket)) {
    const Token open = cur_;
    if (!enterExpr(cur_))
      return e;
    ++levels.levels;
    advance();
    auto index = std::make_unique<Expr>();
    index->kind = ExprKind::Index;
    index->range = e->range;
    index->operands.push_back(std::move(e));
    index->operands.push_back(parseExpr());
    e = std::move(index);
    if (panic_)
      return e;
    if (!match(TokenKind::RBracket)) {
      noteOpener(errorAt(cur_, "expected ']' to close index"), open);
      return e;
    }
    e->range = span(e->range, prev_.range);
  }
  return e;
}

/// primary = number | string | "true" | "false" | "undef"
///         | ident [ "(" [ args ] ")" ] | vector | "(" expr ")" ;
ExprPtr Parser::parsePrimary() {
  if (!countNode())
    return errorExpr(cur_.range);
  auto e = std::make_unique<Expr>();
  e->range = cur_.range;
  switch (cur_.kind) {
  case TokenKind::Number:
    e->kind = ExprKind::Number;
    e->number = cur_.number;
    e->text = std::string(cur_.text);
    advance();
    return e;
  case TokenKind::String:
    e->kind = ExprKind::String;
    e->text = decodeString(cur_.text);
    advance();
    return e;
  case TokenKind::KwTrue:
  case TokenKind::KwFalse:
    e->kind = ExprKind::Bool;
    e->boolean = check(TokenKind::KwTrue);
    advance();
    return e;
  case TokenKind::KwUndef:
    e->kind = ExprKind::Undef;
    advance();
    return e;
  case TokenKind::Ident: {
    e->kind = ExprKind::Name;
    e->text = std::string(cur_.text);
    advance();
    if (!check(TokenKind::LParen))
      return e;
    e->kind = ExprKind::Call;
    const Token open = cur_;
    ExprLevels levels{*this};
    if (!enterExpr(cur_))
      return e;
    ++levels.levels;
    advance();
    if (parseArgs(e->args, open))
      e->range = span(e->range, prev_.range);
    return e;
  }
  case TokenKind::LBracket:
    return parseVector();
  case TokenKind::LParen: {
    const Token open = cur_;
    ExprLevels levels{*this};
    if (!enterExpr(cur_))
      return errorExpr(cur_.range);
    ++levels.levels;
    advance();
    ExprPtr inner = parseExpr();
    if (panic_)
      return inner;
    if (!match(TokenKind::RParen)) {
      noteOpener(errorAt(cur_, "expected ')' to close parenthesized expression"), open);
      return inner;
    }
    // Keep the inner node (no Paren kind) but let its range cover the parens,
    // so diagnostics underline what the user wrote.
    inner->range = span(open.range, prev_.range);
    return inner;
  }
  default:
    errorAt(cur_, std::string("expected expression, found ") + tokenKindName(cur_.kind));
    return errorExpr(cur_.range);
  }
}

/// vector = "[" [ expr { "," expr } [ "," ] ] "]" ;
ExprPtr Parser::parseVector() {
  const Token open = cur_;
  auto e = std::make_unique<Expr>();
  e->kind = ExprKind::Vector;
  e->range = cur_.range;
  ExprLevels levels{*this};
  if (!enterExpr(cur_))
    return errorExpr(cur_.range);
  ++levels.levels;
  advance();
  while (!check(TokenKind::RBracket)) {
    e->operands.push_back(parseExpr());
    if (panic_)
      return e;
    if (!match(TokenKind::Comma))
      break;
  }
  if (!match(TokenKind::RBracket)) {
    noteOpener(errorAt(cur_, "expected ']' to close vector"), open);
    return e;
  }
  e->range = span(e->range, prev_.range);
  return e;
}

} // namespace

ast::File parse(SourcePtr source, DiagnosticSink &diags) {
  ast::File file;
  file.source = source;
  if (!source)
    return file;
  if (source->text().size() > kMaxSourceBytes) {
    diags.error(SourceRange{}, "file too large (limit 64 MiB)");
    return file;
  }
  Parser parser(*source, diags);
  file.statements = parser.parseFile();
  return file;
}

} // namespace csgc
