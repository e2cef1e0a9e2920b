# Writes OUT, a C++ header with each asset of DIR (ASSETS, comma-separated) as a byte array
# k_<name> (index.html -> k_index_html) plus its size, so that the server carries its page in
# the binary. Bytes rather than a string literal: -Wpedantic limits literals to 4095 chars.
# Run at build time by server/CMakeLists.txt whenever an asset changes.
string(REPLACE "," ";" ASSETS "${ASSETS}")
set(text "// Generated from server/dashboard/ by embed.cmake: do not edit.\n#pragma once\n\n")
string(APPEND text "#include <cstddef>\n\nnamespace bblib::dashboard_assets {\n\n")
foreach(asset ${ASSETS})
  file(READ ${DIR}/${asset} hex HEX)
  string(LENGTH "${hex}" digits)
  math(EXPR size "${digits} / 2")
  string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
  string(REGEX REPLACE "(0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,0x..,)" "\\1\n" bytes "${bytes}")
  string(REGEX REPLACE "[^A-Za-z0-9]" "_" id ${asset})
  string(APPEND text "inline constexpr unsigned char k_${id}[] = {\n${bytes}0x00};\n")
  string(APPEND text "inline constexpr std::size_t k_${id}_size = ${size};\n\n")
endforeach()
string(APPEND text "}  // namespace bblib::dashboard_assets\n")
file(WRITE ${OUT}.tmp "${text}")
file(COPY_FILE ${OUT}.tmp ${OUT} ONLY_IF_DIFFERENT)
