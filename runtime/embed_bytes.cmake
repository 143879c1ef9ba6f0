# cmake -DINPUT=file -DOUTPUT=file.cpp -DSYMBOL=name -P embed_bytes.cmake
# Writes file.cpp defining csgc::embedded::<name>[] (the bytes, then a 0 so
# text can be read as a C string) and <name>Size (the byte count, without it).
file(READ ${INPUT} hex HEX)
string(LENGTH "${hex}" hex_length)
math(EXPR size "${hex_length} / 2")
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
string(REGEX REPLACE "((0x..,){32})" "\\1\n" bytes "${bytes}")
file(WRITE ${OUTPUT} "// generated from ${INPUT} by embed_bytes.cmake: do not edit\n"
  "#include <cstddef>\n"
  "namespace csgc::embedded {\n"
  "extern const std::size_t ${SYMBOL}Size = ${size};\n"
  "alignas(16) extern const unsigned char ${SYMBOL}[] = {\n${bytes}0x00};\n"
  "} // namespace csgc::embedded\n")
