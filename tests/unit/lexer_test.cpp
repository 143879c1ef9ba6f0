// Lexer: token kinds, spellings, positions and lexical errors.
#include "compiler/parse/lexer.h"
#include "decimal_spellings.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

using namespace csgc;

namespace {

struct Lexed {
  std::shared_ptr<SourceBuffer> source;
  DiagnosticSink diags;
  std::vector<Token> tokens;
  explicit Lexed(std::string text)
      : source(std::make_shared<SourceBuffer>("t.csg", std::move(text))), diags(source),
        tokens(tokenize(*source, diags)) {}
};

std::string where(SourceRange r) { return std::to_string(r.line) + ":" + std::to_string(r.col); }

} // namespace

TEST_CASE("lexer: punctuation and operators", "[lexer]") {
  Lexed l("( ) { } [ ] , ; = ? : + - * / % ! # < <= > >= == != && ||");
  std::vector<TokenKind> expected{
      TokenKind::LParen, TokenKind::RParen, TokenKind::LBrace, TokenKind::RBrace,
      TokenKind::LBracket, TokenKind::RBracket, TokenKind::Comma, TokenKind::Semi,
      TokenKind::Assign, TokenKind::Question, TokenKind::Colon, TokenKind::Plus,
      TokenKind::Minus, TokenKind::Star, TokenKind::Slash, TokenKind::Percent,
      TokenKind::Bang, TokenKind::Hash, TokenKind::Less, TokenKind::LessEqual,
      TokenKind::Greater, TokenKind::GreaterEqual, TokenKind::EqualEqual, TokenKind::BangEqual,
      TokenKind::AmpAmp, TokenKind::PipePipe, TokenKind::EndOfFile};
  REQUIRE(l.tokens.size() == expected.size());
  for (size_t i = 0; i < expected.size(); ++i)
    CHECK(l.tokens[i].kind == expected[i]);
  CHECK(l.tokens[19].text == "<=");
  CHECK(where(l.tokens[19].range) == "1:39");
  CHECK_FALSE(l.diags.hasErrors());
}

TEST_CASE("lexer: positions across lines and comments", "[lexer]") {
  Lexed l("a = 1; // comment\n/* block\ncomment */ cube(\n\tsize=2);");
  REQUIRE(l.tokens.size() == 12);
  CHECK(l.tokens[0].text == "a");
  CHECK(where(l.tokens[0].range) == "1:1");
  CHECK(where(l.tokens[2].range) == "1:5");
  CHECK(l.tokens[4].text == "cube");
  CHECK(where(l.tokens[4].range) == "3:12");
  CHECK(l.tokens[6].text == "size");
  CHECK(where(l.tokens[6].range) == "4:2");
  CHECK(l.tokens[6].range.begin == 45);
  CHECK(l.tokens[6].range.end == 49);
  CHECK(l.tokens[11].kind == TokenKind::EndOfFile);
  CHECK_FALSE(l.diags.hasErrors());
}

TEST_CASE("lexer: numbers keep their spelling and value", "[lexer]") {
  Lexed l("1 1.5 .5 1e-3 2.5E+4 7. 0.1 1e-320");
  REQUIRE(l.tokens.size() == 9);
  const char *spell[] = {"1", "1.5", ".5", "1e-3", "2.5E+4", "7.", "0.1", "1e-320"};
  const double value[] = {1, 1.5, 0.5, 1e-3, 2.5e4, 7, 0.1, 1e-320};
  for (int i = 0; i < 8; ++i) {
    CHECK(l.tokens[i].kind == TokenKind::Number);
    CHECK(l.tokens[i].text == spell[i]);
    CHECK(l.tokens[i].number == value[i]);
  }
  CHECK_FALSE(l.diags.hasErrors()); // denormal 1e-320 is fine
}

TEST_CASE("lexer: a number's value is strtod's, bit for bit", "[lexer]") {
  // Random spellings as exports write them (digits, a point, an exponent),
  // halfway cases, the ends of the range and the underflow to zero: the
  // lexer's value must be the correctly rounded double, as strtod gives it.
  std::vector<std::string> spellings = {"0.1", "1e-400", "2.2250738585072011e-308", "4.9e-324", "2e-324",
                                        "1.7976931348623157e308", "9007199254740993", "0.30000000000000004441",
                                        "123456789012345678901234567890", ".000000000000000000001"};
  for (std::string &d : test::randomDecimals(7, 3000, 20, 2, 330))
    spellings.push_back(std::move(d));
  std::string text;
  for (const std::string &sp : spellings)
    text += sp + " ";
  Lexed l(text);
  REQUIRE(l.tokens.size() == spellings.size() + 1);
  for (size_t i = 0; i < spellings.size(); ++i) {
    INFO(spellings[i]);
    REQUIRE(l.tokens[i].kind == TokenKind::Number);
    const double want = std::strtod(spellings[i].c_str(), nullptr);
    if (std::isinf(want)) {
      CHECK(l.tokens[i].number == 0); // (reported as out of range)
      continue;
    }
    CHECK(std::memcmp(&l.tokens[i].number, &want, sizeof want) == 0);
  }
}

TEST_CASE("lexer: number out of range", "[lexer]") {
  Lexed l("x = 1e400;\ny = 2e+;");
  REQUIRE(l.diags.errorCount() == 2);
  CHECK(l.diags.diagnostics()[0].message == "number literal out of range");
  CHECK(where(l.diags.diagnostics()[0].range) == "1:5");
  CHECK(l.diags.diagnostics()[1].message == "expected digits in the exponent of number literal");
  CHECK(where(l.diags.diagnostics()[1].range) == "2:5");
  CHECK(l.tokens[2].kind == TokenKind::Number);
  CHECK(l.tokens[2].text == "1e400");
  CHECK(l.tokens[6].text == "2e+");
  CHECK(l.tokens[7].kind == TokenKind::Semi);
}

TEST_CASE("lexer: identifiers, $-names and keywords", "[lexer]") {
  Lexed l("$fn $fa _x cube2 true false undef truex");
  REQUIRE(l.tokens.size() == 9);
  CHECK(l.tokens[0].kind == TokenKind::Ident);
  CHECK(l.tokens[0].text == "$fn");
  CHECK(l.tokens[2].text == "_x");
  CHECK(l.tokens[3].text == "cube2");
  CHECK(l.tokens[4].kind == TokenKind::KwTrue);
  CHECK(l.tokens[5].kind == TokenKind::KwFalse);
  CHECK(l.tokens[6].kind == TokenKind::KwUndef);
  CHECK(l.tokens[7].kind == TokenKind::Ident);
  CHECK_FALSE(l.diags.hasErrors());
}

TEST_CASE("lexer: strings and escapes", "[lexer]") {
  Lexed l(R"(color("a\"b\\c\nd\te") "")");
  REQUIRE(l.tokens.size() == 6);
  CHECK(l.tokens[2].kind == TokenKind::String);
  CHECK(l.tokens[2].text == R"("a\"b\\c\nd\te")");
  CHECK(decodeString(l.tokens[2].text) == "a\"b\\c\nd\te");
  CHECK(decodeString(l.tokens[4].text).empty());
  CHECK_FALSE(l.diags.hasErrors());
}

TEST_CASE("lexer: unterminated string and comment are errors at their start", "[lexer]") {
  Lexed s("a = 1;\n  b = \"open;\nc = 2;");
  REQUIRE(s.diags.errorCount() == 1);
  CHECK(s.diags.diagnostics()[0].message == "unterminated string");
  CHECK(where(s.diags.diagnostics()[0].range) == "2:7");
  // The string ends at its line: the next line lexes normally.
  CHECK(s.tokens[7].text == "c");

  Lexed c("a = 1;\n /* never closed\n b = 2;");
  REQUIRE(c.diags.errorCount() == 1);
  CHECK(c.diags.diagnostics()[0].message == "unterminated block comment");
  CHECK(where(c.diags.diagnostics()[0].range) == "2:2");
  CHECK(c.tokens.size() == 5);
}

TEST_CASE("lexer: unknown escape", "[lexer]") {
  Lexed l(R"(x = "a\qb";)");
  REQUIRE(l.diags.errorCount() == 1);
  CHECK(l.diags.diagnostics()[0].message == "unknown escape sequence '\\q' in string");
  CHECK(where(l.diags.diagnostics()[0].range) == "1:7");
}

TEST_CASE("lexer: one error per run of bad bytes, then lexing continues", "[lexer]") {
  std::string text = "a @ b\n\x01\x02\xff c \xc3\xa9 d & $ .";
  Lexed l(text);
  const auto &d = l.diags.diagnostics();
  REQUIRE(l.diags.errorCount() == 6);
  CHECK(d[0].message == "unexpected character '@'");
  CHECK(where(d[0].range) == "1:3");
  CHECK(d[1].message == "3 invalid bytes starting with 0x01");
  CHECK(where(d[1].range) == "2:1");
  CHECK(d[1].range.end - d[1].range.begin == 3);
  CHECK(d[2].message == "non-ASCII character outside a string");
  CHECK(where(d[2].range) == "2:7");
  CHECK(d[3].message == "unexpected character '&'");
  CHECK(d[4].message == "unexpected character '$'");
  CHECK(d[5].message == "unexpected character '.'");
  // Valid tokens between the junk survive.
  std::vector<std::string> idents;
  for (const auto &t : l.tokens)
    if (t.kind == TokenKind::Ident)
      idents.emplace_back(t.text);
  CHECK(idents == std::vector<std::string>{"a", "b", "c", "d"});
}

TEST_CASE("lexer: NUL bytes and CRLF", "[lexer]") {
  std::string text("a\r\n\0b", 5);
  Lexed l(text);
  REQUIRE(l.diags.errorCount() == 1);
  CHECK(l.diags.diagnostics()[0].message == "invalid byte 0x00");
  CHECK(where(l.diags.diagnostics()[0].range) == "2:1");
  CHECK(l.tokens[2].text == "b");
  CHECK(where(l.tokens[2].range) == "2:2");
  CHECK(l.source->lineText(1) == "a");
}
