// Errors raised by readers and writers: they always name the file, and the line or field when
// one applies, so a message can be acted on without opening a debugger.
#pragma once

#include <stdexcept>
#include <string>

namespace hm::formats {

class FormatError : public std::runtime_error {
 public:
  // line <= 0 means "no line" (binary data or a whole-file problem).
  FormatError(std::string file, int line, std::string message)
      : std::runtime_error(Compose(file, line, message)),
        file_(std::move(file)),
        line_(line),
        message_(std::move(message)) {}

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& message() const { return message_; }

  static std::string Compose(const std::string& file, int line, const std::string& message) {
    std::string s = file;
    if (line > 0) s += ":" + std::to_string(line);
    return s + ": " + message;
  }

 private:
  std::string file_;
  int line_;
  std::string message_;
};

}  // namespace hm::formats
