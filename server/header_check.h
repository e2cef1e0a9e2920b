// HeaderSectionCheck: the request line and header bytes of one request, as cpp-httplib 0.11.4
// reads them, checked for what cpp-httplib skips or misreads without a word (docs/server.md,
// "Plain requests"). A Content-Length hidden in such a line would frame the body differently
// for cpp-httplib than for a proxy in front of bblib (request smuggling; RFC 9112 2.2, 5.1, 5.2
// and 6.3; RFC 9110 5.1, 5.6.2 and 8.6). The faults:
// - a line ended by a bare LF (cpp-httplib skips the line) or a CR not followed by LF;
// - a header line without a colon (skipped);
// - a name that is empty or holds a byte that is not a token character: white space or a
//   control byte before the colon ("Content-Length : 5" is another name to cpp-httplib);
// - a line that begins with white space (obsolete line folding);
// - a Content-Length value of anything but digits and white space (cpp-httplib
//   percent-decodes header values: "1%30" is 10 to it).
// The connection feeds it every byte it gives cpp-httplib until the headers are read; PreRoute
// refuses a request with a fault (400) and ends its connection.
//
// Thread-compatible: one per connection.
#pragma once

#include <cstddef>

namespace bblib {

class HeaderSectionCheck {
 public:
  // A new request: its request line comes first.
  void Start() { *this = HeaderSectionCheck(); }
  // The next `n` bytes of the request line and headers.
  void Feed(const char* p, std::size_t n);
  // What is wrong, or nullptr (a constant text for the answer).
  const char* fault() const { return fault_; }

 private:
  const char* fault_ = nullptr;
  std::size_t line_bytes_ = 0;  // of the current line so far, CR included
  bool first_line_ = true;      // the request line
  bool colon_ = false;          // the current line's colon came
  bool bad_name_ = false;       // its name holds a byte that is not a token character
  bool length_value_ = false;   // its value is a Content-Length's
  int length_match_ = 0;        // how much of "content-length" its name matched (-1: not it)
  char previous_ = '\0';
};

}  // namespace bblib
