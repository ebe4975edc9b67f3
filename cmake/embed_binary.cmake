# cmake -DIN=file -DOUT=file.cpp -DNAME=symbol -P embed_binary.cmake: IN's bytes as a C++ array
# (the generator binary carries the one copy of a file built with it).
file(READ ${IN} hex HEX)
string(LENGTH "${hex}" n)
math(EXPR size "${n} / 2")
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
string(REGEX REPLACE "(0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,)" "\\1\n" bytes "${bytes}")
file(WRITE ${OUT}.new "// Written by CMake from ${IN}: do not edit.\n#include <cstddef>\nextern const unsigned char ${NAME}[] = {\n${bytes}\n};\nextern const std::size_t ${NAME}_size = ${size};\n")
configure_file(${OUT}.new ${OUT} COPYONLY)
