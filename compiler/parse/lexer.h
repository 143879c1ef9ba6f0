// lexer.h: source bytes -> tokens.
//
// The lexer reports its own errors (bad bytes, unterminated strings and
// comments, out-of-range numbers) into the sink and keeps going, so one pass
// finds every lexical problem. It never allocates per token: tokens are views
// into the SourceBuffer, which must outlive them.
#pragma once

#include "compiler/parse/token.h"
#include "compiler/source/diagnostics.h"

#include <string>
#include <vector>

namespace csgc {

class Lexer {
public:
  Lexer(const SourceBuffer &source, DiagnosticSink &diags);

  // The next token; EndOfFile forever once the input is exhausted.
  Token next();

private:
  void skipWhitespaceAndComments();
  Token make(TokenKind kind, uint32_t begin);
  Token lexNumber(uint32_t begin);
  Token lexString(uint32_t begin);
  Token lexIdent(uint32_t begin);
  Token lexBadBytes(uint32_t begin);
  bool atEnd() const { return pos_ >= text_.size(); }
  char peek(size_t ahead = 0) const {
    return pos_ + ahead < text_.size() ? text_[pos_ + ahead] : '\0';
  }

  const SourceBuffer &source_;
  std::string_view text_;
  DiagnosticSink &diags_;
  uint32_t line_ = 0; // the line index of the last token (SourceBuffer::rangeAt)
  uint32_t pos_ = 0;
};

// Lex a whole buffer (tests, tools). The last token is EndOfFile.
std::vector<Token> tokenize(const SourceBuffer &source, DiagnosticSink &diags);

// The value of a String token's spelling (quotes removed, escapes decoded).
// The lexer has already reported bad escapes; they decode to themselves.
std::string decodeString(std::string_view spelling);

} // namespace csgc
