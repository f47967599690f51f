// Parameter checks that name the field and the violated rule.
//
// Every validate() in the library reports through ParameterError, which derives
// from std::invalid_argument so that the Python bindings raise ValueError.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace stringnet {

class ParameterError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// A call outside a function's domain (e.g. a potential evaluated at or inside its
// safety distance). Derives from std::domain_error: Python sees ValueError.
class DomainError : public std::domain_error {
 public:
  using std::domain_error::domain_error;
};

namespace check {

// Each throws ParameterError("<field> = <value>: must be <rule>") when the rule fails.
void finite(std::string_view field, double value);
void positive(std::string_view field, double value);
void non_negative(std::string_view field, double value);
void greater(std::string_view field, double value, std::string_view other, double bound);
void greater_equal(std::string_view field, double value, std::string_view other, double bound);
void less(std::string_view field, double value, std::string_view other, double bound);
void less_equal(std::string_view field, double value, std::string_view other, double bound);
void within(std::string_view field, double value, std::string_view other, double bound);  // |value| <= bound
void open_interval(std::string_view field, double value, double lo, double hi);

// "prefix.field", or just "field" when prefix is empty.
std::string join(std::string_view prefix, std::string_view field);

}  // namespace check
}  // namespace stringnet
