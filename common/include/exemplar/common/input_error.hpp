// InputError: bad input to any reader or planner stage, naming the offending
// field by its JSON-style path ("target.vertices[2]") beside what is wrong.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace exemplar {

class InputError : public std::runtime_error {
 public:
  InputError(std::string field, std::string what)
      : std::runtime_error(field + ": " + what), field_(std::move(field)), message_(std::move(what)) {}
  const std::string& field() const { return field_; }
  const std::string& message() const { return message_; }  // what() without the field

 private:
  std::string field_, message_;
};

}  // namespace exemplar
