#include "stringnet/validate.hpp"

#include <cmath>
#include <sstream>

namespace stringnet::check {
namespace {

[[noreturn]] void fail(std::string_view field, double value, const std::string& rule) {
  std::ostringstream msg;
  msg.precision(10);
  msg << field << " = " << value << ": must be " << rule;
  throw ParameterError(msg.str());
}

std::string describe(std::string_view op, std::string_view other, double bound) {
  std::ostringstream s;
  s.precision(10);
  s << op << ' ' << other << " (" << bound << ')';
  return s.str();
}

}  // namespace

void finite(std::string_view field, double value) {
  if (!std::isfinite(value)) fail(field, value, "a finite number");
}

void positive(std::string_view field, double value) {
  finite(field, value);
  if (!(value > 0.0)) fail(field, value, "positive");
}

void non_negative(std::string_view field, double value) {
  finite(field, value);
  if (!(value >= 0.0)) fail(field, value, "non-negative");
}

void greater(std::string_view field, double value, std::string_view other, double bound) {
  finite(field, value);
  if (!(value > bound)) fail(field, value, describe("greater than", other, bound));
}

void greater_equal(std::string_view field, double value, std::string_view other, double bound) {
  finite(field, value);
  if (!(value >= bound)) fail(field, value, describe("at least", other, bound));
}

void less(std::string_view field, double value, std::string_view other, double bound) {
  finite(field, value);
  if (!(value < bound)) fail(field, value, describe("less than", other, bound));
}

void less_equal(std::string_view field, double value, std::string_view other, double bound) {
  finite(field, value);
  if (!(value <= bound)) fail(field, value, describe("at most", other, bound));
}

void within(std::string_view field, double value, std::string_view other, double bound) {
  finite(field, value);
  if (!(std::abs(value) <= bound)) fail(field, value, describe("within +-", other, bound));
}

void open_interval(std::string_view field, double value, double lo, double hi) {
  finite(field, value);
  if (!(value > lo && value < hi)) {
    std::ostringstream rule;
    rule << "in the open interval (" << lo << ", " << hi << ')';
    fail(field, value, rule.str());
  }
}

std::string join(std::string_view prefix, std::string_view field) {
  if (prefix.empty()) return std::string(field);
  std::string out(prefix);
  out += '.';
  out += field;
  return out;
}

}  // namespace stringnet::check
