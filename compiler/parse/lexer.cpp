// lexer.cpp: the hand-written scanner for grammar/csg.ebnf's lexical rules.
#include "compiler/parse/lexer.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace csgc {

const char *tokenKindName(TokenKind kind) {
  switch (kind) {
  case TokenKind::EndOfFile: return "end of file";
  case TokenKind::Error: return "invalid token";
  case TokenKind::Ident: return "identifier";
  case TokenKind::Number: return "number";
  case TokenKind::String: return "string";
  case TokenKind::KwTrue: return "'true'";
  case TokenKind::KwFalse: return "'false'";
  case TokenKind::KwUndef: return "'undef'";
  case TokenKind::LParen: return "'('";
  case TokenKind::RParen: return "')'";
  case TokenKind::LBrace: return "'{'";
  case TokenKind::RBrace: return "'}'";
  case TokenKind::LBracket: return "'['";
  case TokenKind::RBracket: return "']'";
  case TokenKind::Comma: return "','";
  case TokenKind::Semi: return "';'";
  case TokenKind::Assign: return "'='";
  case TokenKind::Question: return "'?'";
  case TokenKind::Colon: return "':'";
  case TokenKind::Plus: return "'+'";
  case TokenKind::Minus: return "'-'";
  case TokenKind::Star: return "'*'";
  case TokenKind::Slash: return "'/'";
  case TokenKind::Percent: return "'%'";
  case TokenKind::Bang: return "'!'";
  case TokenKind::Hash: return "'#'";
  case TokenKind::Less: return "'<'";
  case TokenKind::LessEqual: return "'<='";
  case TokenKind::Greater: return "'>'";
  case TokenKind::GreaterEqual: return "'>='";
  case TokenKind::EqualEqual: return "'=='";
  case TokenKind::BangEqual: return "'!='";
  case TokenKind::AmpAmp: return "'&&'";
  case TokenKind::PipePipe: return "'||'";
  }
  return "token";
}

namespace {

bool isDigit(char c) { return c >= '0' && c <= '9'; }
bool isIdentStart(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
bool isIdentChar(char c) { return isIdentStart(c) || isDigit(c); }
bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }

// Whether a valid token (or whitespace, or a comment) can start at text[i].
bool startsToken(std::string_view text, size_t i) {
  const char c = text[i];
  const char next = i + 1 < text.size() ? text[i + 1] : '\0';
  if (isSpace(c) || isIdentStart(c) || isDigit(c))
    return true;
  switch (c) {
  case '$': return isIdentChar(next);
  case '.': return isDigit(next);
  case '&': return next == '&';
  case '|': return next == '|';
  case '"': case '/': case '(': case ')': case '{': case '}': case '[': case ']':
  case ',': case ';': case '=': case '?': case ':': case '+': case '-': case '*':
  case '%': case '!': case '#': case '<': case '>':
    return true;
  default:
    return false;
  }
}

// Whether `bytes` is well-formed UTF-8 made only of multi-byte sequences.
bool isNonAsciiUtf8(std::string_view bytes) {
  size_t i = 0;
  while (i < bytes.size()) {
    const auto c = static_cast<unsigned char>(bytes[i]);
    size_t len = c >= 0xF0 && c <= 0xF4 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 && c <= 0xDF ? 2 : 0;
    if (c >= 0xF5)
      len = 0;
    if (len == 0 || i + len > bytes.size())
      return false;
    for (size_t k = 1; k < len; ++k)
      if ((static_cast<unsigned char>(bytes[i + k]) & 0xC0) != 0x80)
        return false;
    i += len;
  }
  return true;
}

} // namespace

Lexer::Lexer(const SourceBuffer &source, DiagnosticSink &diags)
    : source_(source), text_(source.text()), diags_(diags) {}

Token Lexer::make(TokenKind kind, uint32_t begin) {
  Token t;
  t.kind = kind;
  t.text = text_.substr(begin, pos_ - begin);
  t.range = source_.rangeAt(begin, pos_, line_);
  return t;
}

/// comment       = line_comment | block_comment ;
/// line_comment  = "//" { any_byte - newline } ;
/// block_comment = "/*" { any_byte } "*/" ;
void Lexer::skipWhitespaceAndComments() {
  while (!atEnd()) {
    const char c = peek();
    if (isSpace(c)) {
      ++pos_;
    } else if (c == '/' && peek(1) == '/') {
      while (!atEnd() && peek() != '\n')
        ++pos_;
    } else if (c == '/' && peek(1) == '*') {
      const uint32_t begin = pos_;
      const size_t close = text_.find("*/", pos_ + 2);
      if (close == std::string_view::npos) {
        diags_.error(source_.rangeAt(begin, begin + 2), "unterminated block comment");
        pos_ = static_cast<uint32_t>(text_.size());
      } else {
        pos_ = static_cast<uint32_t>(close + 2);
      }
    } else {
      return;
    }
  }
}

Token Lexer::next() {
  skipWhitespaceAndComments();
  const uint32_t begin = pos_;
  if (atEnd())
    return make(TokenKind::EndOfFile, begin);

  if (!startsToken(text_, pos_))
    return lexBadBytes(begin);

  const char c = peek();
  if (isDigit(c) || c == '.')
    return lexNumber(begin);
  if (isIdentStart(c) || c == '$')
    return lexIdent(begin);
  if (c == '"')
    return lexString(begin);

  // Punctuation: two-character operators first.
  const char n = peek(1);
  auto two = [&](TokenKind kind) { pos_ += 2; return make(kind, begin); };
  auto one = [&](TokenKind kind) { pos_ += 1; return make(kind, begin); };
  switch (c) {
  case '<': return n == '=' ? two(TokenKind::LessEqual) : one(TokenKind::Less);
  case '>': return n == '=' ? two(TokenKind::GreaterEqual) : one(TokenKind::Greater);
  case '=': return n == '=' ? two(TokenKind::EqualEqual) : one(TokenKind::Assign);
  case '!': return n == '=' ? two(TokenKind::BangEqual) : one(TokenKind::Bang);
  case '&': return two(TokenKind::AmpAmp);
  case '|': return two(TokenKind::PipePipe);
  case '(': return one(TokenKind::LParen);
  case ')': return one(TokenKind::RParen);
  case '{': return one(TokenKind::LBrace);
  case '}': return one(TokenKind::RBrace);
  case '[': return one(TokenKind::LBracket);
  case ']': return one(TokenKind::RBracket);
  case ',': return one(TokenKind::Comma);
  case ';': return one(TokenKind::Semi);
  case '?': return one(TokenKind::Question);
  case ':': return one(TokenKind::Colon);
  case '+': return one(TokenKind::Plus);
  case '-': return one(TokenKind::Minus);
  case '*': return one(TokenKind::Star);
  case '/': return one(TokenKind::Slash);
  case '%': return one(TokenKind::Percent);
  case '#': return one(TokenKind::Hash);
  default: return lexBadBytes(begin); // unreachable: startsToken said yes
  }
}

/// number   = ( digits [ "." { digit } ] | "." digits ) [ exponent ] ;
/// exponent = ( "e" | "E" ) [ "+" | "-" ] digits ;
Token Lexer::lexNumber(uint32_t begin) {
  while (isDigit(peek()))
    ++pos_;
  if (peek() == '.') {
    ++pos_;
    while (isDigit(peek()))
      ++pos_;
  }
  bool badExponent = false;
  if (peek() == 'e' || peek() == 'E') {
    size_t k = 1;
    if (peek(k) == '+' || peek(k) == '-')
      ++k;
    if (isDigit(peek(k))) {
      pos_ += static_cast<uint32_t>(k);
      while (isDigit(peek()))
        ++pos_;
    } else {
      // "1e" or "1e+": the exponent has no digits. Swallow the marker so the
      // parser does not see a stray identifier `e`.
      pos_ += static_cast<uint32_t>(k);
      badExponent = true;
    }
  }
  Token t = make(TokenKind::Number, begin);
  if (badExponent) {
    diags_.error(t.range, "expected digits in the exponent of number literal");
    return t;
  }
  // from_chars: correctly rounded, as strtod is, without a copy or the
  // locale; out of range (either way) is left to strtod, which tells an
  // overflow (infinity) from an underflow (zero or a subnormal).
  const auto [end, ec] = std::from_chars(t.text.data(), t.text.data() + t.text.size(), t.number);
  if (ec != std::errc() || end != t.text.data() + t.text.size()) {
    const std::string spelling(t.text);
    t.number = std::strtod(spelling.c_str(), nullptr);
  }
  if (std::isinf(t.number)) {
    diags_.error(t.range, "number literal out of range");
    t.number = 0; // keep later stages away from the infinity
  }
  return t;
}

/// ident = ( letter | "_" | "$" ( letter | digit | "_" ) ) { letter | digit | "_" } ;
Token Lexer::lexIdent(uint32_t begin) {
  ++pos_; // the first character ($ or a letter), checked by startsToken
  while (isIdentChar(peek()))
    ++pos_;
  Token t = make(TokenKind::Ident, begin);
  if (t.text == "true")
    t.kind = TokenKind::KwTrue;
  else if (t.text == "false")
    t.kind = TokenKind::KwFalse;
  else if (t.text == "undef")
    t.kind = TokenKind::KwUndef;
  return t;
}

/// string = '"' { string_byte | escape } '"' ;
/// escape = "\" ( '"' | "\" | "n" | "t" | "r" ) ;
Token Lexer::lexString(uint32_t begin) {
  ++pos_; // opening quote
  while (!atEnd() && peek() != '"' && peek() != '\n') {
    if (peek() == '\\') {
      const char e = peek(1);
      if (e == '"' || e == '\\' || e == 'n' || e == 't' || e == 'r') {
        pos_ += 2;
        continue;
      }
      if (e != '\n' && e != '\0') {
        diags_.error(source_.rangeAt(pos_, pos_ + 2),
                     std::string("unknown escape sequence '\\") + e + "' in string");
        pos_ += 2;
        continue;
      }
    }
    ++pos_;
  }
  if (peek() != '"') {
    // Strings end at the line: a missing quote costs one line, not the file.
    diags_.error(source_.rangeAt(begin, begin + 1), "unterminated string");
    return make(TokenKind::Error, begin);
  }
  ++pos_; // closing quote
  return make(TokenKind::String, begin);
}

// Any byte that cannot start a token: one error for the whole run.
Token Lexer::lexBadBytes(uint32_t begin) {
  while (!atEnd() && !startsToken(text_, pos_))
    ++pos_;
  Token t = make(TokenKind::Error, begin);
  bool printable = true;
  for (char c : t.text)
    printable = printable && c > 0x20 && c < 0x7f;
  if (printable) {
    std::string shown(t.text.substr(0, 16));
    diags_.error(t.range, std::string(t.text.size() == 1 ? "unexpected character '"
                                                          : "unexpected characters '") +
                              shown + (t.text.size() > 16 ? "...'" : "'"));
  } else if (isNonAsciiUtf8(t.text)) {
    diags_.error(t.range, "non-ASCII character outside a string");
  } else {
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02x", static_cast<unsigned char>(t.text[0]));
    if (t.text.size() == 1)
      diags_.error(t.range, std::string("invalid byte ") + hex);
    else
      diags_.error(t.range, std::to_string(t.text.size()) + " invalid bytes starting with " + hex);
  }
  return t;
}

std::vector<Token> tokenize(const SourceBuffer &source, DiagnosticSink &diags) {
  Lexer lexer(source, diags);
  std::vector<Token> tokens;
  do
    tokens.push_back(lexer.next());
  while (tokens.back().kind != TokenKind::EndOfFile);
  return tokens;
}

std::string decodeString(std::string_view spelling) {
  if (spelling.size() >= 1 && spelling.front() == '"')
    spelling.remove_prefix(1);
  if (!spelling.empty() && spelling.back() == '"')
    spelling.remove_suffix(1);
  std::string out;
  out.reserve(spelling.size());
  for (size_t i = 0; i < spelling.size(); ++i) {
    const char c = spelling[i];
    if (c != '\\' || i + 1 == spelling.size()) {
      out += c;
      continue;
    }
    const char e = spelling[++i];
    switch (e) {
    case 'n': out += '\n'; break;
    case 't': out += '\t'; break;
    case 'r': out += '\r'; break;
    case '"': out += '"'; break;
    case '\\': out += '\\'; break;
    default: out += '\\'; out += e; break;
    }
  }
  return out;
}

} // namespace csgc
