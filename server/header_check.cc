#include "server/header_check.h"

#include <string_view>

namespace bblib {

namespace {

// RFC 9110 5.6.2 tchar.
bool TokenByte(char c) {
  if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9')) return true;
  return std::string_view("!#$%&'*+-.^_`|~").find(c) != std::string_view::npos;
}

}  // namespace

void HeaderSectionCheck::Feed(const char* p, std::size_t n) {
  static constexpr std::string_view kLength = "content-length";
  constexpr int kLengthSize = static_cast<int>(kLength.size());
  for (std::size_t i = 0; i < n && fault_ == nullptr; ++i) {
    const char c = p[i];
    if (previous_ == '\r' && c != '\n') {
      fault_ = "a CR in the header section is not followed by LF";
    } else if (c == '\n') {
      if (previous_ != '\r') {
        fault_ = "a line of the header section ends in a bare LF (send CRLF)";
      } else if (!first_line_ && line_bytes_ > 1 && !colon_) {  // not the blank line
        fault_ = "a header line has no colon";
      }
      first_line_ = false;
      line_bytes_ = 0;
      colon_ = bad_name_ = length_value_ = false;
      length_match_ = 0;
    } else if (c == '\r') {
      ++line_bytes_;
    } else {
      if (!first_line_ && !colon_) {
        if (c == ':') {
          colon_ = true;
          if (line_bytes_ == 0 || bad_name_) {
            fault_ = "a header name is empty or holds white space or a byte that is not a token "
                     "character";
          }
          length_value_ = length_match_ == kLengthSize;
        } else {
          if (line_bytes_ == 0 && (c == ' ' || c == '\t')) {
            fault_ = "a header line begins with white space (obsolete line folding)";
          }
          if (!TokenByte(c)) bad_name_ = true;
          const char lower = c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c;
          const bool next = length_match_ >= 0 && length_match_ < kLengthSize &&
                            kLength[static_cast<std::size_t>(length_match_)] == lower;
          length_match_ = next ? length_match_ + 1 : -1;
        }
      } else if (length_value_ && !(c >= '0' && c <= '9') && c != ' ' && c != '\t') {
        fault_ = "a Content-Length holds more than digits";
      }
      ++line_bytes_;
    }
    previous_ = c;
  }
}

}  // namespace bblib
