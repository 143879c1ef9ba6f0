// token.h: the tokens of the .csg language.
//
// A token is a view into its SourceBuffer (no copy) plus its position, so the
// parser can point any diagnostic at the exact bytes it came from.
#pragma once

#include "compiler/source/source.h"

#include <cstdint>
#include <string_view>

namespace csgc {

enum class TokenKind : uint8_t {
  EndOfFile,
  Error, // a bad byte run or an unterminated string; already reported

  Ident,  // cube, $fn, my_name2
  Number, // 1 1.5 .5 1e-3 2.5E+4
  String, // "text" (spelling includes the quotes and escapes)

  KwTrue,
  KwFalse,
  KwUndef,

  LParen,   // (
  RParen,   // )
  LBrace,   // {
  RBrace,   // }
  LBracket, // [
  RBracket, // ]
  Comma,    // ,
  Semi,     // ;
  Assign,   // =
  Question, // ?
  Colon,    // :

  Plus,    // +
  Minus,   // -
  Star,    // *  (multiply, or the disable modifier at a statement start)
  Slash,   // /
  Percent, // %  (modulo, or the background modifier)
  Bang,    // !  (not, or the root modifier)
  Hash,    // #  (the highlight modifier only)

  Less,         // <
  LessEqual,    // <=
  Greater,      // >
  GreaterEqual, // >=
  EqualEqual,   // ==
  BangEqual,    // !=
  AmpAmp,       // &&
  PipePipe,     // ||
};

struct Token {
  TokenKind kind = TokenKind::EndOfFile;
  std::string_view text; // the spelling, pointing into the source
  SourceRange range;
  double number = 0; // Number: the literal rounded to double (strtod)
};

// A short human name for a token kind, for diagnostics and tests ("')'",
// "identifier", "end of file").
const char *tokenKindName(TokenKind kind);

} // namespace csgc
