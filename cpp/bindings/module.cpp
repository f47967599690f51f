// Python bindings: translation only. Per-agent arrays cross as
// Eigen::Ref<const Points> (row-major N x 2), so a C-contiguous float64 (N, 2) array
// is read in place; other real array-likes are converted by pybind11, and anything
// that is not (N, 2) is a TypeError. Point functions of the core are mapped over rows.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <cmath>
#include <thread>
#include <type_traits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "stringnet/assignment.hpp"
#include "stringnet/barrier.hpp"
#include "stringnet/integrator.hpp"
#include "stringnet/path.hpp"
#include "stringnet/blend.hpp"
#include "stringnet/bounds.hpp"
#include "stringnet/params.hpp"
#include "stringnet/potential.hpp"
#include "stringnet/scenario.hpp"
#include "stringnet/simulator.hpp"
#include "stringnet/superellipse.hpp"
#include "stringnet/swarms.hpp"
#include "stringnet/teams.hpp"
#include "stringnet/validate.hpp"
#include "stringnet/vector_ops.hpp"
#include "stringnet/virtual_agent.hpp"

namespace py = pybind11;
using namespace stringnet;
using namespace pybind11::literals;

namespace {

// A function of a Scenario that validates the Scenario first (one edited from Python).
template <class R, class... Args>
auto validated(R (*f)(const Scenario&, Args...)) {
  return [f](const Scenario& s, Args... args) {
    s.validate();
    return f(s, args...);
  };
}

using ScalarsIn = Eigen::Ref<const Eigen::VectorXd>;
using Bools = Eigen::Matrix<bool, Eigen::Dynamic, 1>;
using PointsIn = Eigen::Map<const Points>;

// An (N, 2) argument: the array that owns the data (the caller's own when it is
// C-contiguous float64, else a converted copy) and a row-major view of it.
struct PointsArg {
  py::array_t<double, py::array::c_style> owner;
  PointsIn view;
};

// A point argument: both coordinates finite (ParameterError naming it).
void check_point(const std::string& name, const Vec2& p) {
  check::finite(name + "[0]", p.x());
  check::finite(name + "[1]", p.y());
}

PointsArg points(const char* name, const py::handle& obj) {
  const py::array any = py::array::ensure(obj);
  if (!any) throw py::type_error(std::string(name) + ": expected an (N, 2) array of real numbers");
  const char kind = any.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw py::type_error(std::string(name) + ": expected real numbers, got dtype " + std::string(py::str(any.dtype())));
  if (any.ndim() != 2 || any.shape(1) != 2) {
    std::string shape = "(";
    for (py::ssize_t d = 0; d < any.ndim(); ++d) shape += (d ? ", " : "") + std::to_string(any.shape(d));
    if (any.ndim() == 1) shape += ",";
    throw py::type_error(std::string(name) + ": expected shape (N, 2), got " + shape + ")");
  }
  auto owner = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(any);
  const PointsIn view(owner.data(), owner.shape(0), 2);
  return {owner, view};
}

void require_finite(const char* name, const PointsIn& a) {
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    if (!std::isfinite(a(i, 0)) || !std::isfinite(a(i, 1)))
      throw py::value_error(std::string(name) + ": row " + std::to_string(i) + " is not finite");
}

void require_not_nan(const char* name, const ScalarsIn& a) {
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (std::isnan(a[i])) throw py::value_error(std::string(name) + ": element " + std::to_string(i) + " is NaN");
}

void require_rows(const char* name, const PointsIn& a, const char* ref_name, Eigen::Index rows) {
  if (a.rows() != rows)
    throw py::type_error(std::string(name) + ": has " + std::to_string(a.rows()) + " rows, " + ref_name +
                         " has " + std::to_string(rows) + "; both must be (N, 2)");
}

MovingPoint row(const PointsIn& r, const PointsIn& v, Eigen::Index i) {
  return {r.row(i).transpose(), v.row(i).transpose()};
}

// An (n, 2) array whose row i is f(i).
template <class F>
Points map_rows(Eigen::Index n, F&& f) {
  Points out(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) out.row(i) = f(i).transpose();
  return out;
}

template <class M>
struct IsOptional : std::false_type {};
template <class M>
struct IsOptional<std::optional<M>> : std::true_type {
  using value_type = M;
};
template <class M>
constexpr bool is_plain_number() {
  return std::is_arithmetic_v<M> && !std::is_same_v<M, bool>;
}
template <class M>
constexpr bool is_number() {
  if constexpr (IsOptional<M>::value) return is_plain_number<typename IsOptional<M>::value_type>();
  else return is_plain_number<M>();
}
template <class M>
constexpr bool kIsNumber = is_number<M>();
template <class M>
constexpr bool kIsInteger = std::is_integral_v<M>;

// Binds a parameter struct: fields (def_readwrite), keyword construction that
// rejects unknown names and validates, repr, as_dict and validate().
template <class T>
class StructBinder {
 public:
  StructBinder(py::module_& m, const char* name, const char* doc)
      : cls_(m, name, doc), names_(std::make_shared<std::vector<std::string>>()) {}

  template <class M>
  StructBinder& field(const char* name, M T::*member, const char* doc) {
    if constexpr (kIsNumber<M>) {
      // pybind11 would take True as 1.0: a boolean is not a number, as in scenario files.
      const std::string label = std::string(py::str(cls_.attr("__name__"))) + "." + name;
      const std::string rule = kIsInteger<M> ? "an integer" : "a number";
      cls_.def_property(
          name, [member](const T& self) { return self.*member; },
          [member, label, rule](T& self, const py::object& value) {
            if (py::isinstance<py::bool_>(value)) throw py::type_error(label + ": must be " + rule + ", got a boolean");
            try {
              self.*member = value.cast<M>();
            } catch (const py::cast_error&) {
              throw py::type_error(label + ": must be " + rule + ", got " + std::string(py::repr(value)));
            }
          },
          doc);
    } else {
      cls_.def_readwrite(name, member, doc);
    }
    names_->push_back(name);
    return *this;
  }

  py::class_<T>& finish() {
    auto names = names_;
    const std::string type_name = py::str(cls_.attr("__name__"));
    cls_.def(py::init([names, type_name](const py::kwargs& kwargs) {
               py::object obj = py::cast(T{});
               for (auto item : kwargs) {
                 const std::string key = py::str(item.first);
                 if (std::find(names->begin(), names->end(), key) == names->end())
                   throw py::type_error(type_name + ": unknown field '" + key + "'");
                 py::setattr(obj, key.c_str(), item.second);
               }
               T value = obj.cast<T>();
               value.validate(type_name);
               return value;
             }),
             "Keyword construction: every field has a documented default; unknown names are a TypeError "
             "and the result is validated (ValueError naming the field and the rule).");
    cls_.def(
        "validate", [type_name](const T& self) { self.validate(type_name); },
        "Raise ValueError naming the first field that breaks its rule.");
    cls_.def(
        "as_dict",
        [names](const py::object& self) {
          py::dict out;
          for (const auto& n : *names) {
            py::object v = self.attr(n.c_str());
            if (py::hasattr(v, "as_dict")) v = v.attr("as_dict")();
            else if (py::isinstance<py::array>(v)) v = v.attr("tolist")();
            out[n.c_str()] = v;
          }
          return out;
        },
        "The fields as a (nested) dict of plain Python values.");
    cls_.def("__repr__", [names, type_name](const py::object& self) {
      std::string s = type_name + "(";
      for (std::size_t i = 0; i < names->size(); ++i) {
        if (i) s += ", ";
        py::object v = self.attr((*names)[i].c_str());
        if (py::isinstance<py::array>(v)) v = v.attr("tolist")();
        s += (*names)[i] + "=" + std::string(py::repr(v));
      }
      return s + ")";
    });
    cls_.def("__copy__", [](const T& self) { return T(self); });
    cls_.def("__deepcopy__", [](const T& self, const py::dict&) { return T(self); }, "memo"_a);
    cls_.attr("fields") = py::tuple(py::cast(*names));
    return cls_;
  }

 private:
  py::class_<T> cls_;
  std::shared_ptr<std::vector<std::string>> names_;
};

void bind_params(py::module_& m) {
  StructBinder<Doublet>(m, "Doublet", "Blending doublet (lo, hi) of eq. (1): sigma = 1 at and below lo, 0 at and above hi.")
      .field("lo", &Doublet::lo, "lower end (sigma = 1)")
      .field("hi", &Doublet::hi, "upper end (sigma = 0)")
      .finish();
  StructBinder<Potential>(m, "Potential", "Potential V(R; R_hat, R_tilde) and the gains of u_p (eqs. potential_function1, potential_function_control).")
      .field("R_hat", &Potential::R_hat, "safety distance [m]")
      .field("R_tilde", &Potential::R_tilde, "desired gap beyond R_hat [m]; V's minimum ln 2 is at R_hat + R_tilde")
      .field("mu", &Potential::mu, "gain on -grad V [m^2/s^2]")
      .field("zeta", &Potential::zeta, "gain on the relative velocity [1/s]")
      .finish();
  py::enum_<DragModel>(m, "DragModel", "The drag F(v) in v' = u - F(v).")
      .value("linear", DragModel::Linear)
      .value("quadratic", DragModel::Quadratic);
  StructBinder<EnvironmentParams>(m, "EnvironmentParams", "The environment: the drag, linear (C_d v) or quadratic (C_d |v| v).")
      .field("drag", &EnvironmentParams::drag, "C_d [1/s] (linear) or [1/m] (quadratic)")
      .field("drag_model", &EnvironmentParams::drag_model, "linear (the paper's) or quadratic (the authors' later work)")
      .finish()
      .def("top_speed", &EnvironmentParams::top_speed, "max_accel"_a, "The top speed under an input bound [m/s].");
  StructBinder<PairAvoidance>(m, "PairAvoidance", "Avoidance term blended over a Euclidean distance.")
      .field("potential", &PairAvoidance::potential, "the pair's potential and gains")
      .field("blend", &PairAvoidance::blend, "blending doublet [m]")
      .finish();
  py::enum_<ObstacleBlend>(m, "ObstacleBlend", "What an obstacle term blends over.")
      .value("levels", ObstacleBlend::Levels)
      .value("distance", ObstacleBlend::Distance);
  StructBinder<ObstacleAvoidance>(m, "ObstacleAvoidance", "Avoidance term toward beta/delta-agents on superelliptic obstacle contours.")
      .field("potential", &ObstacleAvoidance::potential, "potential and gains toward the contour agent")
      .field("clearance", &ObstacleAvoidance::clearance, "contour's clearance around the rectangle [m]")
      .field("level_offsets", &ObstacleAvoidance::level_offsets, "blending levels above xi^m [-]")
      .field("blend_over", &ObstacleAvoidance::blend_over, "levels (superelliptic, the paper) or distance (from the contour)")
      .field("distance_blend", &ObstacleAvoidance::distance_blend, "blending distances from the contour [m]")
      .finish();
  py::enum_<AttackerStrategy>(m, "AttackerStrategy", "The attackers' plan: the paper's flock, or a swarm that splits on purpose.")
      .value("flock", AttackerStrategy::Flock)
      .value("split", AttackerStrategy::Split);
  py::enum_<SplitTrigger>(m, "SplitTrigger", "When a splitting swarm splits.")
      .value("distance", SplitTrigger::Distance)
      .value("detection", SplitTrigger::Detection)
      .value("net", SplitTrigger::Net);
  StructBinder<SplitParams>(m, "SplitParams", "The adversary that splits (strategy = split).")
      .field("groups", &SplitParams::groups, "how many groups it parts into [-]")
      .field("trigger", &SplitParams::trigger, "distance (a defender this near), detection (the defence's), net (a string within sensing)")
      .field("distance", &SplitParams::distance, "the distance trigger: a defender this near some attacker [m]")
      .field("aim_spread", &SplitParams::aim_spread, "the groups' aim points on P's boundary, over +- this about the swarm's bearing [rad]")
      .field("flank", &SplitParams::flank, "each group first to a point halfway to P, up to this far beside the swarm's line (0: straight) [m]")
      .finish();
  StructBinder<FlockingParams>(m, "FlockingParams", "The attackers' flocking controller (eqs. att_flock_control1-3).")
      .field("radius", &FlockingParams::radius, "rho_a [m]")
      .field("max_accel", &FlockingParams::max_accel, "u_ma [m/s^2]")
      .field("k_goal", &FlockingParams::k_goal, "k_a^r toward r_p [1/s^2]")
      .field("k_goal_velocity", &FlockingParams::k_goal_velocity, "the goal term's velocity feedback [1/s]")
      .field("neighbor_radius", &FlockingParams::neighbor_radius, "G_a: neighbours closer than this [m]")
      .field("defender_sensing_radius", &FlockingParams::defender_sensing_radius, "rho_a^s for defenders [m]")
      .field("string_sensing_radius", &FlockingParams::string_sensing_radius, "sensing radius for strings [m]")
      .field("neighbor", &FlockingParams::neighbor, "V_ai^ai' over G_a, blended")
      .field("defender", &FlockingParams::defender, "defender avoidance (eq. att_flock_control2)")
      .field("string", &FlockingParams::string, "string avoidance (eq. att_flock_control3)")
      .field("obstacle", &FlockingParams::obstacle, "obstacle avoidance via beta-agents")
      .field("strategy", &FlockingParams::strategy, "flock (the paper's) or split (parts into groups once it senses the defenders)")
      .field("split", &FlockingParams::split, "the splitting adversary's parameters")
      .finish();
  StructBinder<DefenderParams>(m, "DefenderParams", "The defenders' bodies and collision avoidance u_col.")
      .field("radius", &DefenderParams::radius, "rho_d [m]")
      .field("max_accel", &DefenderParams::max_accel, "u_md [m/s^2]")
      .field("defender", &DefenderParams::defender, "inter-defender avoidance")
      .field("obstacle", &DefenderParams::obstacle, "obstacle avoidance via delta-agents")
      .finish();
  StructBinder<FiniteTimeParams>(m, "FiniteTimeParams", "The finite-time tracker of eq. (def_control1).")
      .field("k_ft_position", &FiniteTimeParams::k_ft_position, "k1")
      .field("k_ft_velocity", &FiniteTimeParams::k_ft_velocity, "k2")
      .field("alpha_velocity", &FiniteTimeParams::alpha_velocity, "alpha2 in (0, 1)")
      .finish()
      .def_property_readonly("alpha_position", &FiniteTimeParams::alpha_position, "alpha1 = alpha2 / (2 - alpha2)");
  StructBinder<FormationParams>(m, "FormationParams", "The linear StringNet formation tracker of eq. (def_control2) and Theorem 1.")
      .field("k_sn_position", &FormationParams::k_sn_position, "k1 [1/s^2]")
      .field("k_sn_velocity", &FormationParams::k_sn_velocity, "k2 [1/s]")
      .field("connectivity", &FormationParams::connectivity, "delta-agent on the attackers' connectivity region")
      .field("c0", &FormationParams::c0, "Theorem 1's c0 in (0, 1)")
      .field("disturbance_bound", &FormationParams::disturbance_bound, "bound on ||v_ac'|| [m/s^2]; None: 2 u_ma")
      .finish()
      .def("disturbance", &FormationParams::disturbance, "attacker_max_accel"_a, "The disturbance bound in use.");
  StructBinder<HerdingParams>(m, "HerdingParams", "The herding virtual agent of eq. (def_des_control3).")
      .field("k_herd_position", &HerdingParams::k_herd_position, "k1 [1/s^2]")
      .field("k_herd_velocity", &HerdingParams::k_herd_velocity, "velocity feedback on the goal term [1/s] (0: the paper's)")
      .field("max_accel_herd", &HerdingParams::max_accel_herd, "u_md^h < u_ma [m/s^2]; None: herd_fraction u_ma")
      .field("herd_fraction", &HerdingParams::herd_fraction, "u_md^h over u_ma when max_accel_herd is None")
      .field("k_route_position", &HerdingParams::k_route_position, "route tracker's position gain [1/s^2]")
      .field("k_route_velocity", &HerdingParams::k_route_velocity, "route tracker's velocity gain [1/s]")
      .field("route_input", &HerdingParams::route_input, "the share of u_md^h the route's reference asks [-]")
      .field("route_braking", &HerdingParams::route_braking, "the route's largest deceleration [m/s^2]")
      .field("obstacle", &HerdingParams::obstacle, "obstacle avoidance of the virtual agent (clearance: margin beyond the footprint)")
      .field("protected_area", &HerdingParams::protected_area, "keeping the formation off the protected area")
      .finish()
      .def("accel", &HerdingParams::accel, "attacker_max_accel"_a, "The u_md^h in use.");
  StructBinder<StringNetParams>(m, "StringNetParams", "All controllers' parameters, with the rules that tie them.")
      .field("environment", &StringNetParams::environment, "EnvironmentParams")
      .field("attackers", &StringNetParams::attackers, "FlockingParams")
      .field("defenders", &StringNetParams::defenders, "DefenderParams")
      .field("finite_time", &StringNetParams::finite_time, "FiniteTimeParams")
      .field("formation", &StringNetParams::formation, "FormationParams")
      .field("herding", &StringNetParams::herding, "HerdingParams")
      .finish();
}

void bind_blocks(py::module_& m) {
  m.def(
      "blend",
      [](const Doublet& d, py::array_t<double> delta) {
        d.validate("blend");
        return py::vectorize([&d](double x) {
          if (std::isnan(x)) throw py::value_error("delta: NaN");
          return blend(d, x);
        })(std::move(delta));
      },
      "doublet"_a, "delta"_a, "sigma(delta) of eq. (1), elementwise.");
  m.def(
      "blend_derivative",
      [](const Doublet& d, py::array_t<double> delta) {
        d.validate("blend_derivative");
        return py::vectorize([&d](double x) {
          if (std::isnan(x)) throw py::value_error("delta: NaN");
          return blend_derivative(d, x);
        })(std::move(delta));
      },
      "doublet"_a, "delta"_a, "d sigma / d delta, elementwise.");
  m.def(
      "blend_coefficients",
      [](const Doublet& d) {
        d.validate("blend_coefficients");
        return blend_coefficients(d);
      },
      "doublet"_a, "(A, B, C, D) of eq. (1).");

  m.def(
      "sig",
      [](const py::object& x_obj, double alpha) {
        const PointsArg x_arg = points("x", x_obj);
        const PointsIn& x = x_arg.view;
        check::positive("alpha", alpha);
        require_finite("x", x);
        return map_rows(x.rows(), [&](Eigen::Index i) { return Vec2(sig(x.row(i).transpose(), alpha)); });
      },
      "x"_a, "alpha"_a, "sig^alpha(x) = x ||x||^(alpha-1) per row; 0 at x = 0.");
  m.def(
      "saturate",
      [](const py::object& u_obj, double u_max) {
        const PointsArg u_arg = points("u", u_obj);
        const PointsIn& u = u_arg.view;
        check::non_negative("u_max", u_max);
        require_finite("u", u);
        return map_rows(u.rows(), [&](Eigen::Index i) { return Vec2(saturate(u.row(i).transpose(), u_max)); });
      },
      "u"_a, "u_max"_a, "min(u_max, ||u||) u / ||u|| per row; 0 at u = 0.");

  m.def(
      "potential_value",
      [](const Potential& p, py::array_t<double> R) {
        p.validate("potential_value");
        return py::vectorize([&p](double x) { return potential_value(p, x); })(std::move(R));
      },
      "potential"_a, "R"_a, "V(R), elementwise; ValueError at or inside R_hat.");
  m.def(
      "potential_derivative",
      [](const Potential& p, py::array_t<double> R) {
        p.validate("potential_derivative");
        return py::vectorize([&p](double x) { return potential_derivative(p, x); })(std::move(R));
      },
      "potential"_a, "R"_a, "dV/dR, elementwise.");
  m.def(
      "potential_gradient",
      [](const Potential& p, const py::object& r_i_obj, const py::object& r_j_obj) {
        const PointsArg r_i_arg = points("r_i", r_i_obj);
        const PointsIn& r_i = r_i_arg.view;
        const PointsArg r_j_arg = points("r_j", r_j_obj);
        const PointsIn& r_j = r_j_arg.view;
        p.validate("potential_gradient");
        require_rows("r_j", r_j, "r_i", r_i.rows());
        require_finite("r_i", r_i);
        require_finite("r_j", r_j);
        return map_rows(r_i.rows(), [&](Eigen::Index i) { return Vec2(potential_gradient(p, r_i.row(i).transpose(), r_j.row(i).transpose())); });
      },
      "potential"_a, "r_i"_a, "r_j"_a, "grad_{r_i} V(||r_i - r_j||) per row.");
  m.def(
      "potential_control",
      [](const Potential& p, const py::object& r_i_obj, const py::object& v_i_obj, const py::object& r_j_obj, const py::object& v_j_obj) {
        const PointsArg r_i_arg = points("r_i", r_i_obj);
        const PointsIn& r_i = r_i_arg.view;
        const PointsArg v_i_arg = points("v_i", v_i_obj);
        const PointsIn& v_i = v_i_arg.view;
        const PointsArg r_j_arg = points("r_j", r_j_obj);
        const PointsIn& r_j = r_j_arg.view;
        const PointsArg v_j_arg = points("v_j", v_j_obj);
        const PointsIn& v_j = v_j_arg.view;
        p.validate("potential_control");
        const Eigen::Index n = r_i.rows();
        require_rows("v_i", v_i, "r_i", n);
        require_rows("r_j", r_j, "r_i", n);
        require_rows("v_j", v_j, "r_i", n);
        for (auto [name, a] : {std::pair<const char*, const PointsIn*>{"r_i", &r_i}, {"v_i", &v_i}, {"r_j", &r_j}, {"v_j", &v_j}})
          require_finite(name, *a);
        return map_rows(n, [&](Eigen::Index i) { return Vec2(potential_control(p, row(r_i, v_i, i), row(r_j, v_j, i))); });
      },
      "potential"_a, "r_i"_a, "v_i"_a, "r_j"_a, "v_j"_a, "u_p = -zeta (v_i - v_j) - mu grad V per row.");

  py::class_<Rectangle>(m, "Rectangle", "Axis-aligned rectangle {|x - x_o| <= w/2, |y - y_o| <= h/2}.")
      .def(py::init([](const Vec2& center, double width, double height) {
             Rectangle r{center, width, height};
             r.validate();
             return r;
           }),
           "center"_a, "width"_a, "height"_a)
      .def_readwrite("center", &Rectangle::center)
      .def_readwrite("width", &Rectangle::width)
      .def_readwrite("height", &Rectangle::height)
      .def("validate", [](const Rectangle& r) { r.validate(); })
      .def("__repr__", [](const Rectangle& r) {
        return "Rectangle(center=[" + std::to_string(r.center.x()) + ", " + std::to_string(r.center.y()) +
               "], width=" + std::to_string(r.width) + ", height=" + std::to_string(r.height) + ")";
      });

  py::class_<Superellipse>(m, "Superellipse", "Superelliptic distance E and its contour E = level (eq. superEllipticDist).")
      .def(py::init([](const Vec2& center, double a, double b, double n, double level) {
             Superellipse s{center, a, b, n, level};
             s.validate();
             return s;
           }),
           "center"_a, "a"_a, "b"_a, "n"_a, "level"_a)
      .def_static("around", &Superellipse::around, "rectangle"_a, "clearance"_a,
                  "The contour rule: E = 0 through the corners, level through the inflated corners.")
      .def_readwrite("center", &Superellipse::center)
      .def_readwrite("a", &Superellipse::a)
      .def_readwrite("b", &Superellipse::b)
      .def_readwrite("n", &Superellipse::n)
      .def_readwrite("level", &Superellipse::level)
      .def("validate", [](const Superellipse& s) { s.validate(); })
      .def(
          "distance",
          [](const Superellipse& s, const py::object& r_obj) {
            const PointsArg r_arg = points("points", r_obj);
            const PointsIn& r = r_arg.view;
            s.validate();
            require_finite("points", r);
            Eigen::VectorXd out(r.rows());
            for (Eigen::Index i = 0; i < r.rows(); ++i) out[i] = s.distance(r.row(i).transpose());
            return out;
          },
          "points"_a, "E per row.")
      .def(
          "gradient",
          [](const Superellipse& s, const py::object& r_obj) {
            const PointsArg r_arg = points("points", r_obj);
            const PointsIn& r = r_arg.view;
            s.validate();
            require_finite("points", r);
            return map_rows(r.rows(), [&](Eigen::Index i) { return Vec2(s.gradient(r.row(i).transpose())); });
          },
          "points"_a, "grad E per row.")
      .def(
          "project",
          [](const Superellipse& s, const py::object& r_obj) {
            const PointsArg r_arg = points("points", r_obj);
            const PointsIn& r = r_arg.view;
            s.validate();
            require_finite("points", r);
            const Eigen::Index n = r.rows();
            Points point(n, 2), normal(n, 2), tangent(n, 2);
            Bools inside(n);
            {
              py::gil_scoped_release release;
              for (Eigen::Index i = 0; i < n; ++i) {
                const ContourPoint q = s.project(r.row(i).transpose());
                point.row(i) = q.point.transpose();
                normal.row(i) = q.normal.transpose();
                tangent.row(i) = q.tangent.transpose();
                inside[i] = q.inside;
              }
            }
            return py::make_tuple(point, normal, tangent, inside);
          },
          "points"_a, "Nearest contour points: (points, outward normals, tangents, inside).")
      .def("__repr__", [](const Superellipse& s) {
        return "Superellipse(center=[" + std::to_string(s.center.x()) + ", " + std::to_string(s.center.y()) +
               "], a=" + std::to_string(s.a) + ", b=" + std::to_string(s.b) + ", n=" + std::to_string(s.n) +
               ", level=" + std::to_string(s.level) + ")";
      });

  py::class_<Circle>(m, "Circle", "A circle that may move, e.g. the attackers' connectivity region.")
      .def(py::init([](const Vec2& center, double radius, const Vec2& center_velocity) {
             check::finite("center[0]", center.x());
             check::finite("center[1]", center.y());
             check::positive("radius", radius);
             check::finite("center_velocity[0]", center_velocity.x());
             check::finite("center_velocity[1]", center_velocity.y());
             return Circle{center, radius, center_velocity};
           }),
           "center"_a, "radius"_a, "center_velocity"_a = Vec2::Zero())
      .def_readwrite("center", &Circle::center)
      .def_readwrite("radius", &Circle::radius)
      .def_readwrite("center_velocity", &Circle::center_velocity);

  m.def(
      "contour_agents",
      [](const Superellipse& s, const py::object& r_obj, const py::object& v_obj) {
        const PointsArg r_arg = points("positions", r_obj);
        const PointsIn& r = r_arg.view;
        const PointsArg v_arg = points("velocities", v_obj);
        const PointsIn& v = v_arg.view;
        s.validate();
        require_rows("velocities", v, "positions", r.rows());
        require_finite("positions", r);
        require_finite("velocities", v);
        Points pos(r.rows(), 2), vel(r.rows(), 2);
        for (Eigen::Index i = 0; i < r.rows(); ++i) {
          const MovingPoint a = contour_agent(s, row(r, v, i));
          pos.row(i) = a.position.transpose();
          vel.row(i) = a.velocity.transpose();
        }
        return py::make_tuple(pos, vel);
      },
      "superellipse"_a, "positions"_a, "velocities"_a,
      "beta/delta-agents on the contour: (positions, velocities (v . t) t).");
  m.def(
      "circle_agents",
      [](const Circle& c, const py::object& r_obj, const py::object& v_obj) {
        const PointsArg r_arg = points("positions", r_obj);
        const PointsIn& r = r_arg.view;
        const PointsArg v_arg = points("velocities", v_obj);
        const PointsIn& v = v_arg.view;
        require_rows("velocities", v, "positions", r.rows());
        require_finite("positions", r);
        require_finite("velocities", v);
        Points pos(r.rows(), 2), vel(r.rows(), 2);
        for (Eigen::Index i = 0; i < r.rows(); ++i) {
          const MovingPoint a = circle_agent(c, row(r, v, i));
          pos.row(i) = a.position.transpose();
          vel.row(i) = a.velocity.transpose();
        }
        return py::make_tuple(pos, vel);
      },
      "circle"_a, "positions"_a, "velocities"_a, "delta-agents on a circle: (positions, velocities).");
  m.def(
      "string_agents",
      [](const py::object& p0_obj, const py::object& v0_obj, const py::object& p1_obj, const py::object& v1_obj, const py::object& r_obj) {
        const PointsArg p0_arg = points("end0_positions", p0_obj);
        const PointsIn& p0 = p0_arg.view;
        const PointsArg v0_arg = points("end0_velocities", v0_obj);
        const PointsIn& v0 = v0_arg.view;
        const PointsArg p1_arg = points("end1_positions", p1_obj);
        const PointsIn& p1 = p1_arg.view;
        const PointsArg v1_arg = points("end1_velocities", v1_obj);
        const PointsIn& v1 = v1_arg.view;
        const PointsArg r_arg = points("points", r_obj);
        const PointsIn& r = r_arg.view;
        const Eigen::Index n = r.rows();
        require_rows("end0_positions", p0, "points", n);
        require_rows("end0_velocities", v0, "points", n);
        require_rows("end1_positions", p1, "points", n);
        require_rows("end1_velocities", v1, "points", n);
        for (auto [name, a] : {std::pair<const char*, const PointsIn*>{"end0_positions", &p0}, {"end0_velocities", &v0},
                               {"end1_positions", &p1}, {"end1_velocities", &v1}, {"points", &r}})
          require_finite(name, *a);
        Points pos(n, 2), vel(n, 2);
        Eigen::VectorXd t(n);
        for (Eigen::Index i = 0; i < n; ++i) {
          const StringPoint s = string_agent(row(p0, v0, i), row(p1, v1, i), r.row(i).transpose());
          pos.row(i) = s.point.position.transpose();
          vel.row(i) = s.point.velocity.transpose();
          t[i] = s.t;
        }
        return py::make_tuple(pos, vel, t);
      },
      "end0_positions"_a, "end0_velocities"_a, "end1_positions"_a, "end1_velocities"_a, "points"_a,
      "Projection of each point on its string: (positions, velocities, t).");
  m.def(
      "blended_avoidance",
      [](const Potential& p, const Doublet& d, const ScalarsIn& delta, const py::object& r_i_obj, const py::object& v_i_obj,
         const py::object& r_j_obj, const py::object& v_j_obj) {
        const PointsArg r_i_arg = points("r_i", r_i_obj);
        const PointsIn& r_i = r_i_arg.view;
        const PointsArg v_i_arg = points("v_i", v_i_obj);
        const PointsIn& v_i = v_i_arg.view;
        const PointsArg r_j_arg = points("r_j", r_j_obj);
        const PointsIn& r_j = r_j_arg.view;
        const PointsArg v_j_arg = points("v_j", v_j_obj);
        const PointsIn& v_j = v_j_arg.view;
        p.validate("blended_avoidance.potential");
        d.validate("blended_avoidance.blend");
        const Eigen::Index n = r_i.rows();
        if (delta.size() != n) throw py::type_error("delta: must have one element per row of r_i");
        require_not_nan("delta", delta);
        require_rows("v_i", v_i, "r_i", n);
        require_rows("r_j", r_j, "r_i", n);
        require_rows("v_j", v_j, "r_i", n);
        for (auto [name, a] : {std::pair<const char*, const PointsIn*>{"r_i", &r_i}, {"v_i", &v_i}, {"r_j", &r_j}, {"v_j", &v_j}})
          require_finite(name, *a);
        return map_rows(n, [&](Eigen::Index i) { return Vec2(blended_avoidance(p, d, delta[i], row(r_i, v_i, i), row(r_j, v_j, i))); });
      },
      "potential"_a, "blend"_a, "delta"_a, "r_i"_a, "v_i"_a, "r_j"_a, "v_j"_a,
      "sigma(delta) u_p(x_i^j) per row; the potential is not evaluated where sigma = 0.");

  m.def("minimum_defenders", &minimum_defenders, "rho_ac"_a, "b_d"_a, "rho_sn_max"_a, "N_d^min of the StringNet formation section.");
  m.def("defenders_needed", &defenders_needed, "derived"_a,
        "The defenders a swarm's net needs: N_d^min (three at least) where a net fits, else the tightest net's sides holding rho_ac.");
  m.def("net_defenders", &net_defenders, "rho_sn"_a, "rho_ac"_a, "b_d"_a, "most"_a = 64,
        "The fewest sides n >= 3 whose polygon of radius rho_sn holds rho_ac + b_d in its inscribed circle (a team's size).");
  m.def("solve_lyapunov", &solve_lyapunov, "A"_a, "Q"_a, "P with A^T P + P A = -Q.");
  py::class_<TrackingBound>(m, "TrackingBound", "Theorem 1's constants and the bound b_d.")
      .def_readonly("P", &TrackingBound::P)
      .def_readonly("c1", &TrackingBound::c1)
      .def_readonly("c2", &TrackingBound::c2)
      .def_readonly("c3", &TrackingBound::c3)
      .def_readonly("c4", &TrackingBound::c4)
      .def_readonly("bound", &TrackingBound::bound)
      .def("__repr__", [](const TrackingBound& t) { return "TrackingBound(bound=" + std::to_string(t.bound) + ")"; });
  m.def("tracking_error_bound", &tracking_error_bound, "k_position"_a, "k_velocity"_a, "disturbance"_a, "c0"_a,
        "Q"_a = Eigen::Matrix2d::Identity(), "Theorem 1: b_d = (c4/c3) sqrt(c2/c1) disturbance / c0.");
  m.def("peak_tracking_error", &peak_tracking_error, "k_position"_a, "k_velocity"_a, "disturbance"_a,
        "The practical b_d: disturbance times the integral of |h|, h the error's impulse response.");
  m.def("herding_overshoot", py::overload_cast<double, double>(&herding_overshoot), "max_accel_herd"_a, "drag"_a,
        "rho_bar = u_md^h (1 - ln 2) / C_d^2 (the linear drag).");
  m.def("herding_overshoot", py::overload_cast<double, const EnvironmentParams&>(&herding_overshoot),
        "max_accel_herd"_a, "environment"_a,
        "rho_bar for the environment's drag: u_md^h (1 - ln 2) / C_d^2 (linear) or ln 2 / (2 C_d) (quadratic).");

  m.def(
      "_buffer_address", [](const py::object& a_obj) {
      const PointsArg a_arg = points("points", a_obj);
      const PointsIn& a = a_arg.view; return reinterpret_cast<std::uintptr_t>(a.data()); }, "points"_a,
      "Address of the data the core sees for an (N, 2) argument (tests that no copy was made).");
}

// Hands a vector's storage to NumPy without a copy.
template <class T>
py::array_t<T> take(std::vector<T>&& data, std::vector<py::ssize_t> shape) {
  auto* owned = new std::vector<T>(std::move(data));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, owned->data(), free_when_done);
}

py::dict phase_times_dict(const PhaseTimes& t) {
  auto opt = [](const std::optional<double>& v) { return v ? py::cast(*v) : py::none(); };
  py::dict times;
  times["detected"] = opt(t.detected);
  times["in_place"] = opt(t.in_place);
  times["gathered"] = opt(t.gathered);
  times["net_closed"] = opt(t.net_closed);
  times["herded"] = opt(t.herded);
  return times;
}

py::dict summary_dict(const RunSummary& s) {
  py::dict d;
  d["outcome"] = outcome_name(s.outcome);
  d["reason"] = s.reason;
  d["t_final"] = s.t_final;
  d["steps"] = s.steps;
  auto opt = [](const std::optional<double>& v) { return v ? py::cast(*v) : py::none(); };
  d["phase_times"] = phase_times_dict(s.phase_times);
  py::dict ratios;
  const char* names[kRatioCount] = {"dd", "ad", "aa", "ao", "do", "as"};
  for (int k = 0; k < kRatioCount; ++k) ratios[names[k]] = s.max_ratios[static_cast<std::size_t>(k)];
  d["max_ratios"] = ratios;
  d["attackers_in_safe_area"] = s.attackers_in_safe_area;
  d["defenders_in_safe_area"] = s.defenders_in_safe_area;
  py::dict contacts;
  contacts["count"] = s.contacts.contacts;
  contacts["max_normal_speed"] = s.contacts.max_normal_speed;
  contacts["max_impulse_per_mass"] = s.contacts.max_impulse;
  contacts["closest_approach"] = std::isfinite(s.closest_string) ? py::cast(s.closest_string) : py::none();
  d["contacts"] = contacts;
  const RunSummary::ProtectedMargin& m = s.protected_margin;
  if (m.attacker < 0) {
    d["protected_margin"] = py::none();
  } else {
    py::dict margin;
    margin["distance"] = m.distance;
    margin["attacker"] = m.attacker;
    margin["t"] = m.t;
    d["protected_margin"] = margin;
  }
  // Per phase: the fraction of its steps at which each agent's input was at its bound.
  py::dict saturation;
  const char* phases[4] = {"idle", "gathering", "formation", "herding"};
  for (std::size_t ph = 0; ph < 4; ++ph) {
    const long steps = s.saturation.steps[ph];
    auto fractions = [steps](const std::vector<long>& counts) {
      std::vector<double> out;
      for (long c : counts) out.push_back(steps > 0 ? double(c) / double(steps) : 0.0);
      return out;
    };
    py::dict entry;
    entry["steps"] = steps;
    entry["defenders"] = fractions(s.saturation.defenders[ph]);
    entry["attackers"] = fractions(s.saturation.attackers[ph]);
    entry["filtered"] = fractions(s.saturation.filtered[ph]);
    saturation[phases[ph]] = entry;
  }
  d["saturation"] = saturation;
  py::dict filter;
  filter["on"] = s.safety_filter.on;
  filter["infeasible_steps"] = s.safety_filter.infeasible;
  filter["first_infeasible"] = opt(s.safety_filter.first_time);
  filter["first_hazards"] = s.safety_filter.first.empty() ? py::none() : py::cast(s.safety_filter.first);
  d["safety_filter"] = filter;
  py::list replans;
  for (const PlanEvent& e : s.replans) {
    py::dict event;
    event["t"] = e.t;
    event["why"] = e.why;
    event["what"] = e.what;
    replans.append(event);
  }
  d["replans"] = replans;
  py::dict split;
  split["t"] = s.attackers_split ? py::object(py::float_(*s.attackers_split)) : py::object(py::none());
  split["groups"] = s.attacker_groups;
  d["attackers_split"] = split;
  py::dict swarms;
  swarms["eps"] = s.swarms.eps;
  swarms["eps_guaranteed"] = s.swarms.eps_guaranteed;
  swarms["largest_count"] = s.swarms.largest_count;
  swarms["last_clustered"] = s.swarms.last_clustered;
  py::list swarm_events, swarm_list;
  for (const SwarmEvent& e : s.swarms.events) {
    py::dict event;
    event["t"] = e.t;
    event["kind"] = e.kind;
    event["from"] = e.from;
    event["into"] = e.into;
    swarm_events.append(event);
  }
  for (const Swarm& w : s.swarms.swarms) {
    py::dict one;
    one["id"] = w.id;
    one["members"] = w.members;
    one["center"] = std::vector<double>{w.center.x(), w.center.y()};
    one["radius"] = w.radius;
    swarm_list.append(one);
  }
  swarms["events"] = swarm_events;
  swarms["swarms"] = swarm_list;
  swarms["unclustered"] = s.swarms.unclustered;
  d["swarms"] = swarms;
  py::list teams;
  const char* phase_names[4] = {"idle", "gathering", "formation", "herding"};
  for (const TeamReport& t : s.teams) {
    py::dict team;
    team["id"] = t.id;
    team["swarm"] = t.swarm < 0 ? py::object(py::none()) : py::object(py::int_(t.swarm));
    team["safe_area"] = t.safe_area;
    team["formed"] = t.formed;
    team["dissolved"] = opt(t.dissolved);
    team["defenders"] = t.defenders;
    team["attackers"] = t.attackers;
    team["roles"] = t.roles;
    team["phase"] = phase_names[static_cast<std::size_t>(t.phase)];
    team["net_closed"] = t.net_closed;
    team["holds_net"] = t.holds_net;
    team["rho_ac"] = t.rho_ac;
    team["rho_sn"] = t.rho_sn;
    team["phase_times"] = phase_times_dict(t.times);
    teams.append(team);
  }
  d["teams"] = teams;
  d["untaken"] = s.untaken;
  d["wall_seconds"] = s.wall_seconds;
  py::dict recording;
  recording["every"] = s.recording.every;
  recording["steps"] = s.recording.steps;
  recording["decimations"] = s.recording.decimations;
  d["recording"] = recording;
  d["roles"] = s.roles;
  d["gathering_center"] = std::vector<double>{s.gathering_center.x(), s.gathering_center.y()};
  py::dict gathering;
  gathering["found"] = s.gathering.found;
  gathering["degraded"] = s.gathering.degraded;
  gathering["broken"] = s.gathering.broken;
  gathering["distance_from_p"] = s.gathering.from_p;
  gathering["lead_time"] = s.gathering.lead;
  d["gathering"] = gathering;
  py::dict tracking;
  tracking["formation"] = s.tracking_errors.formation;
  tracking["herding"] = s.tracking_errors.herding;
  d["tracking_error"] = tracking;
  d["path_heading"] = s.path_heading;
  std::vector<std::vector<double>> path;
  for (const auto& v : s.expected_path) path.push_back({v.x(), v.y()});
  d["expected_path"] = path;
  std::vector<std::vector<std::vector<double>>> routes;
  for (const auto& route : s.defender_routes) {
    routes.emplace_back();
    for (const auto& v : route) routes.back().push_back({v.x(), v.y()});
  }
  d["defender_routes"] = routes;
  py::dict herding;
  herding["planned"] = s.herding_route.planned;
  herding["found"] = s.herding_route.found;
  herding["length"] = s.herding_route.length;
  herding["duration"] = s.herding_route.duration;
  herding["share"] = s.herding_route.share;
  std::vector<std::vector<double>> herd_path;
  for (const auto& v : s.herding_route.path) herd_path.push_back({v.x(), v.y()});
  herding["path"] = herd_path;
  d["herding_route"] = herding;
  return d;
}

py::dict recording_dict(Recording&& r) {
  const auto T = static_cast<py::ssize_t>(r.steps());
  const py::ssize_t na = r.n_attackers, nd = r.n_defenders;
  py::dict d;
  d["time"] = take(std::move(r.time), {T});
  d["attacker_positions"] = take(std::move(r.attacker_r), {T, na, 2});
  d["attacker_velocities"] = take(std::move(r.attacker_v), {T, na, 2});
  d["attacker_controls"] = take(std::move(r.attacker_u), {T, na, 2});
  d["defender_positions"] = take(std::move(r.defender_r), {T, nd, 2});
  d["defender_velocities"] = take(std::move(r.defender_v), {T, nd, 2});
  d["defender_controls"] = take(std::move(r.defender_u), {T, nd, 2});
  d["acom"] = take(std::move(r.acom), {T, 2});
  d["virtual_agent"] = take(std::move(r.herd), {T, 2});
  d["ratios"] = take(std::move(r.ratios), {T, kRatioCount});
  d["phase"] = take(std::move(r.phase), {T});
  d["strings"] = take(std::move(r.strings), {T, nd});
  d["links"] = take(std::move(r.links), {T, nd});
  d["team"] = take(std::move(r.team), {T, nd});
  return d;
}

void bind_simulation(py::module_& m) {
  py::enum_<Integrator>(m, "Integrator", "Time integration of r' = v, v' = u - C_d v with u held over a step.")
      .value("rk4", Integrator::RK4)
      .value("euler", Integrator::Euler)
      .value("exact", Integrator::Exact);
  py::enum_<RecordOverflow>(m, "RecordOverflow", "What a recording does beyond simulation.record_budget.")
      .value("decimate", RecordOverflow::Decimate)
      .value("refuse", RecordOverflow::Refuse);
  py::enum_<Phase>(m, "Phase", "The defenders' phase.")
      .value("idle", Phase::Idle)
      .value("gathering", Phase::Gathering)
      .value("formation", Phase::Formation)
      .value("herding", Phase::Herding);
  StructBinder<SimulationParams>(m, "SimulationParams", "Fixed-step time stepping.")
      .field("dt", &SimulationParams::dt, "step [s]")
      .field("duration", &SimulationParams::duration, "[s]")
      .field("integrator", &SimulationParams::integrator, "rk4 (default), euler or exact")
      .field("record_every", &SimulationParams::record_every, "keep every k-th step")
      .field("record_budget", &SimulationParams::record_budget, "the most a recording may hold [MiB]")
      .field("record_overflow", &SimulationParams::record_overflow, "decimate (default) or refuse beyond the budget")
      .finish();
  py::enum_<TrackingRule>(m, "TrackingRule", "Which b_d sizes the net when tracking_bound is not given.")
      .value("peak", TrackingRule::Peak)
      .value("theorem", TrackingRule::Theorem);
  py::enum_<GatheringRoute>(m, "GatheringRoute", "How a defender goes to its gathering slot.")
      .value("planned", GatheringRoute::Planned)
      .value("direct", GatheringRoute::Direct);
  py::enum_<FormationRoute>(m, "FormationRoute", "How the defenders go from the semicircle to the StringNet.")
      .value("arcs", FormationRoute::Arcs)
      .value("direct", FormationRoute::Direct);
  py::enum_<FormationSplit>(m, "FormationSplit", "Which way the semicircle closes into the polygon.")
      .value("paper", FormationSplit::Paper)
      .value("both_ends", FormationSplit::BothEnds);
  py::enum_<HerdingRoute>(m, "HerdingRoute", "How the virtual agent takes the net to S.")
      .value("planned", HerdingRoute::Planned)
      .value("direct", HerdingRoute::Direct);
  py::enum_<Teams>(m, "Teams", "How many nets: one team per sub-swarm, or the paper's one net.")
      .value("per_swarm", Teams::PerSwarm)
      .value("one", Teams::One);
  StructBinder<StrategyParams>(m, "StrategyParams", "The defenders' plan; None: derived.")
      .field("rho_ac", &StrategyParams::rho_ac, "attackers' connectivity radius [m]")
      .field("tracking_bound", &StrategyParams::tracking_bound, "b_d [m]; None: by tracking_rule")
      .field("tracking_rule", &StrategyParams::tracking_rule, "peak (default: the error dynamics' worst case) or theorem")
      .field("rho_sn", &StrategyParams::rho_sn, "StringNet radius [m]")
      .field("rho_sn_max", &StrategyParams::rho_sn_max, "largest formation footprint that passes [m]")
      .field("rho_df_s", &StrategyParams::rho_df_s, "gathering semicircle radius [m]")
      .field("rho_df_g", &StrategyParams::rho_df_g, "gathering center's distance from r_p [m]")
      .field("d_ac_max", &StrategyParams::d_ac_max, "ACoM travel during formation [m]")
      .field("epsilon", &StrategyParams::epsilon, "formation starts when ||r_df^g - r_ac|| < epsilon [m]")
      .field("b_close", &StrategyParams::b_close, "in-place tolerance for strings and phases [m]")
      .field("replan_period", &StrategyParams::replan_period, "re-planning period of the expected path while gathering [s]")
      .field("gathering_route", &StrategyParams::gathering_route, "planned (paths around the obstacles) or direct")
      .field("path_clearance", &StrategyParams::path_clearance, "planned paths' margin beyond the obstacle's R_hat [m]")
      .field("path_input", &StrategyParams::path_input, "the share of u_md a planned path's reference asks [-]")
      .field("path_fillet", &StrategyParams::path_fillet, "largest corner arc of a planned path [m]")
      .field("path_corner_cut", &StrategyParams::path_corner_cut, "largest distance of a corner arc from its corner [m]")
      .field("gathering_lead", &StrategyParams::gathering_lead, "the defenders in place this long before the attackers [s]")
      .field("gathering_step", &StrategyParams::gathering_step, "between candidate gathering formations along the path [m]")
      .field("formation_route", &StrategyParams::formation_route, "arcs (round the ACoM) or direct (straight at the places)")
      .field("formation_split", &StrategyParams::formation_split, "paper (D_N goes round one side) or both_ends (D_1 and D_N meet behind)")
      .field("herding_route", &StrategyParams::herding_route, "planned (a route around the obstacles) or direct (the paper's law)")
      .field("supervise", &StrategyParams::supervise, "watch every phase against its prediction and re-plan (off: the paper's phases)")
      .field("late_margin", &StrategyParams::late_margin, "a defender or the closing net this late is replanned for [s]")
      .field("stall_time", &StrategyParams::stall_time, "a swarm or net that comes no nearer for this long has stalled [s]")
      .field("stall_distance", &StrategyParams::stall_distance, "... by this much [m]")
      .field("net_fit", &StrategyParams::net_fit, "shift and turn the closed net's polygon off a place an obstacle blocks (off: round the ACoM)")
      .field("face_p_share", &StrategyParams::face_p_share, "herding: the polygon turns a string's middle toward P, its places at most this share of v_md (0: rigid) [-]")
      .field("teams", &StrategyParams::teams, "per_swarm (a swarm that splits is taken by one team per part) or one (the paper's one net)")
      .field("team_hold", &StrategyParams::team_hold, "the new swarms stand this long before the teams change [s]")
      .finish();
  py::enum_<StringModel>(m, "StringModel", "What a closed string is to the attackers.")
      .value("barrier", StringModel::Barrier)
      .value("sensed", StringModel::Sensed);
  StructBinder<StringsParams>(m, "StringsParams", "The strings: physical barriers (default) or sensed boundaries.")
      .field("model", &StringsParams::model, "barrier (an attacker stops at a string) or sensed (crossing is an escape)")
      .finish();
  StructBinder<SafetyParams>(m, "SafetyParams", "The safety filter on the defenders' inputs (control barrier functions).")
      .field("filter", &SafetyParams::filter, "on (default) or off: the paper's law alone")
      .field("rate", &SafetyParams::rate, "alpha of h' >= -alpha h [1/s]")
      .field("margin", &SafetyParams::margin, "beyond the obstacles' and the other defenders' R_hat [m]")
      .field("attacker_margin", &SafetyParams::attacker_margin, "beyond the attackers' R_hat [m]")
      .field("herding_margin", &SafetyParams::herding_margin, "beyond the attackers' R_hat while herding (their measured acceleration kept) [m]")
      .field("braking", &SafetyParams::braking, "the share of u_md the barriers count on for braking [-]")
      .field("sensing_radius", &SafetyParams::sensing_radius, "each defender's own sensing of the attackers near it, for its barriers [m]")
      .field("push_rate", &SafetyParams::push_rate, "a defender moves toward the obstacle an attacker near it is gap from at most this rate x gap (0: off) [1/s]")
      .field("foreign_clearance", &SafetyParams::foreign_clearance, "with several teams, a defender keeps this far from another team's attackers [m]")
      .finish();
  StructBinder<SwarmsParams>(m, "SwarmsParams", "How the attackers' sub-swarms are found (DBSCAN) and tracked.")
      .field("eps", &SwarmsParams::eps, "DBSCAN's neighbourhood in the weighted state distance; not given: attackers.neighbor_radius [m]")
      .field("min_points", &SwarmsParams::min_points, "a swarm has at least this many attackers (fewer: unclustered)")
      .field("velocity_horizon", &SwarmsParams::velocity_horizon, "a velocity difference counts as the gap it opens in this time [s]")
      .field("period", &SwarmsParams::period, "DBSCAN runs at least this often [s]")
      .field("check_period", &SwarmsParams::check_period, "each swarm's radius is checked against its limit this often [s]")
      .finish();
  StructBinder<SensingParams>(m, "SensingParams", "Gaussian errors on the attacker states the defenders sense.")
      .field("position_noise", &SensingParams::position_noise, "standard deviation [m]")
      .field("velocity_noise", &SensingParams::velocity_noise, "standard deviation [m/s]")
      .field("seed", &SensingParams::seed, "the noise generator's seed")
      .finish();
  py::class_<Disc>(m, "Disc", "A disc: the protected or the safe area.")
      .def(py::init([](const Vec2& c, double r) { return Disc{c, r}; }), "center"_a, "radius"_a)
      .def_readwrite("center", &Disc::center)
      .def_readwrite("radius", &Disc::radius);
  py::class_<Scenario>(m, "Scenario", "A defence scenario (built by stringnet.load_scenario).")
      .def(py::init<>())
      .def_readwrite("simulation", &Scenario::simulation)
      .def_readwrite("params", &Scenario::params)
      .def_readwrite("protected_area", &Scenario::protected_area)
      .def_readwrite("safe_area", &Scenario::safe_area)
      .def_readwrite("extra_safe_areas", &Scenario::extra_safe_areas)
      .def_readwrite("obstacles", &Scenario::obstacles)
      .def_readwrite("attacker_positions", &Scenario::attacker_positions)
      .def_readwrite("attacker_velocities", &Scenario::attacker_velocities)
      .def_readwrite("defender_positions", &Scenario::defender_positions)
      .def_readwrite("defender_velocities", &Scenario::defender_velocities)
      .def_readwrite("sensing_radius", &Scenario::sensing_radius)
      .def_readwrite("sensing", &Scenario::sensing)
      .def_readwrite("strategy", &Scenario::strategy)
      .def_readwrite("strings", &Scenario::strings)
      .def_readwrite("safety", &Scenario::safety)
      .def_readwrite("swarms", &Scenario::swarms)
      .def("validate", &Scenario::validate, "ValueError naming the scenario key and the rule.")
      .def("__copy__", [](const Scenario& s) { return Scenario(s); })
      .def("__deepcopy__", [](const Scenario& s, const py::dict&) { return Scenario(s); }, "memo"_a);
  py::class_<Derived>(m, "Derived", "The plan's quantities in use, given or derived.")
      .def_readonly("v_ma", &Derived::v_ma)
      .def_readonly("v_md", &Derived::v_md)
      .def_readonly("rho_ac", &Derived::rho_ac)
      .def_readonly("b_d_theorem", &Derived::b_d_theorem)
      .def_readonly("b_d_peak", &Derived::b_d_peak)
      .def_readonly("b_d", &Derived::b_d)
      .def_readonly("rho_sn", &Derived::rho_sn)
      .def_readonly("rho_sn_max", &Derived::rho_sn_max)
      .def_readonly("rho_df_s", &Derived::rho_df_s)
      .def_readonly("rho_df_g", &Derived::rho_df_g)
      .def_readonly("d_ac_max", &Derived::d_ac_max)
      .def_readonly("epsilon", &Derived::epsilon)
      .def_readonly("b_close", &Derived::b_close)
      .def_readonly("u_md_h", &Derived::u_md_h)
      .def_readonly("rho_bar", &Derived::rho_bar)
      .def_readonly("herd_clearance", &Derived::herd_clearance)
      .def_readonly("n_d_min", &Derived::n_d_min)
      .def("as_dict", [](const Derived& d) {
        py::dict out;
        out["v_ma"] = d.v_ma, out["v_md"] = d.v_md, out["rho_ac"] = d.rho_ac, out["b_d"] = d.b_d;
        out["b_d_theorem"] = d.b_d_theorem, out["b_d_peak"] = d.b_d_peak, out["rho_sn"] = d.rho_sn, out["rho_sn_max"] = d.rho_sn_max;
        out["rho_df_s"] = d.rho_df_s, out["rho_df_g"] = d.rho_df_g, out["d_ac_max"] = d.d_ac_max;
        out["epsilon"] = d.epsilon, out["b_close"] = d.b_close, out["u_md_h"] = d.u_md_h, out["rho_bar"] = d.rho_bar;
        out["herd_clearance"] = d.herd_clearance, out["n_d_min"] = d.n_d_min;
        return out;
      });
  // A Scenario edited from Python is validated at the boundary, as a file is: a NaN or a
  // coordinate past the world's extent is the ParameterError naming it, not a failure far inside.
  m.def("derive", validated(&derive), "scenario"_a,
        "The plan's quantities (given or by the documented rules); ValueError for an invalid scenario.");
  m.def("given_up", validated(&given_up), "scenario"_a, "derived"_a,
        "Which guarantee of the paper each rule that stands in for a broken inequality gives up, one sentence each.");
  m.def("safe_area_holds_net", validated(&safe_area_holds_net), "scenario"_a, "derived"_a,
        "Can S hold the closed net with b_d to spare? Else the run's goal is contained.");
  m.def("broken_assumptions", validated(&broken_assumptions), "scenario"_a, "derived"_a,
        "Every assumption of the paper that the scenario breaks, one sentence each.");
  m.def(
      "integrate",
      [](Integrator method, double drag, double dt, const py::object& r_obj, const py::object& v_obj,
         const py::object& u_obj, DragModel drag_model) {
        const PointsArg r_arg = points("r", r_obj), v_arg = points("v", v_obj), u_arg = points("u", u_obj);
        require_rows("v", v_arg.view, "r", r_arg.view.rows());
        require_rows("u", u_arg.view, "r", r_arg.view.rows());
        check::positive("dt", dt);
        check::positive("drag", drag);
        if (method == Integrator::Exact && drag_model != DragModel::Linear)
          throw ParameterError("method = exact: only with the linear drag (use rk4 or euler)");
        Points r = r_arg.view, v = v_arg.view;
        const Points u = u_arg.view;
        integrate(method, EnvironmentParams{drag, drag_model}, dt, r, v, u);
        return py::make_tuple(r, v);
      },
      "method"_a, "drag"_a, "dt"_a, "r"_a, "v"_a, "u"_a, "drag_model"_a = DragModel::Linear,
      "One step of r' = v, v' = u - F(v) with u held: (r, v) after dt; F = C_d v (linear) or C_d |v| v.");
  m.def(
      "crosses_string",
      [](const Vec2& a0, const Vec2& a1, const Vec2& p0, const Vec2& p1, const Vec2& q0, const Vec2& q1) {
        const std::pair<const char*, const Vec2*> points[] = {{"attacker_start", &a0}, {"attacker_end", &a1},
                                                              {"end0_start", &p0},     {"end0_end", &p1},
                                                              {"end1_start", &q0},     {"end1_end", &q1}};
        for (const auto& [name, p] : points) check_point(name, *p);
        return crosses_string(a0, a1, p0, p1, q0, q1);
      },
      "attacker_start"_a, "attacker_end"_a, "end0_start"_a, "end0_end"_a, "end1_start"_a, "end1_end"_a,
      "Does the attacker's center cross the string while all three points move linearly over the step?");
  m.def("min_cost_assignment", &min_cost_assignment, "cost"_a, "Column for each row of a square cost matrix, least total.");
  py::class_<TeamPlan>(m, "TeamPlan", "Which defenders take which swarm (assign_teams).")
      .def_readonly("team_of", &TeamPlan::team_of, "per defender, the swarm it joins (-1: none)")
      .def_readonly("served", &TeamPlan::served, "the swarms given a team, in priority order")
      .def_readonly("left", &TeamPlan::left, "the swarms left for want of defenders, in priority order")
      .def_readonly("left_why", &TeamPlan::left_why, "one line per left swarm")
      .def_readonly("cost", &TeamPlan::cost, "the teams' total travel")
      .def("__repr__", [](const TeamPlan& t) {
        return "TeamPlan(served=" + std::to_string(t.served.size()) + " swarms, left=" + std::to_string(t.left.size()) +
               ", cost=" + std::to_string(t.cost) + ")";
      });
  m.def("assign_teams", &assign_teams, "travel"_a, "needed"_a, "priority"_a,
        "Teams for the swarms: served in priority order while their needs fit, every defender used, each served "
        "swarm k given at least needed[k], the total travel(j, k) least (exact).");
  m.attr("EXACT_SPLIT_CHILDREN") = kExactSplitChildren;  // split_line exact up to this many children
  py::class_<LineSplit>(m, "LineSplit", "An open line cut into consecutive pieces, one per child swarm (split_line).")
      .def_readonly("team_of", &LineSplit::team_of, "per defender in line order, the child it joins")
      .def_readonly("order", &LineSplit::order, "the children along the line, first to last")
      .def_readonly("cost", &LineSplit::cost, "the summed distance of each defender to its child's centre")
      .def_readonly("exact", &LineSplit::exact, "every order of the children was tried")
      .def("__repr__", [](const LineSplit& t) {
        return "LineSplit(children=" + std::to_string(t.order.size()) + ", cost=" + std::to_string(t.cost) +
               (t.exact ? ", exact)" : ", ordered)");
      });
  m.def(
      "cluster_attackers",
      [](const Points& r, const Points& v, double eps, int min_points, double velocity_horizon) {
        const ClusterRule rule{eps, min_points, velocity_horizon};
        rule.validate("cluster_attackers");
        NeighborGrid grid;
        return cluster_attackers(r, v, rule, grid);
      },
      "r"_a, "v"_a, "eps"_a, "min_points"_a = 3, "velocity_horizon"_a = 0.5,
      "DBSCAN of the attackers over the state distance sqrt(|dr|^2 + velocity_horizon^2 |dv|^2): a label per "
      "attacker, 0, 1, ... numbered by each cluster's lowest member, -1 unclustered (noise, or a cluster left below "
      "min_points when earlier clusters took its border points). The referee's clustering (swarms.hpp).");
  m.def("split_line", &split_line, "line"_a, "centres"_a, "needed"_a, "exact_limit"_a = kExactSplitChildren,
        "Cut a team's open line into consecutive pieces, child c's of at least needed[c] defenders, least summed "
        "distance to the children's centres (exact up to exact_limit children, else in the centres' order along the line).");
  m.def(
      "shortest_path",
      [](const Vec2& start, const Vec2& goal, const std::vector<Rectangle>& obstacles, double margin) {
        check_point("start", start);
        check_point("goal", goal);
        check::non_negative("margin", margin);
        check::finite("margin", margin);
        for (const auto& r : obstacles) r.validate();
        Points out;
        bool found = false;
        const auto path = shortest_path(start, goal, obstacles, margin, &found);
        if (!found)
          throw DomainError("shortest_path: the goal cannot be reached from the start: the obstacles, grown by "
                            "margin, close it in");
        out.resize(static_cast<Eigen::Index>(path.size()), 2);
        for (std::size_t k = 0; k < path.size(); ++k) out.row(static_cast<Eigen::Index>(k)) = path[k].transpose();
        return out;
      },
      "start"_a, "goal"_a, "obstacles"_a, "margin"_a,
      "Shortest path around the rectangles grown by margin, (K, 2); ValueError when the goal cannot be reached.");
  m.def(
      "run",
      [](const Scenario& scenario, bool record) {
        Simulator sim(scenario);  // validates
        Recording rec;
        RunSummary summary;
        {
          py::gil_scoped_release release;
          summary = sim.run(record ? &rec : nullptr);
        }
        return py::make_tuple(summary_dict(summary), record ? py::object(recording_dict(std::move(rec))) : py::none());
      },
      "scenario"_a, "record"_a = true,
      "Run the closed loop: (summary dict, dict of arrays or None). The GIL is released while it runs.");
  m.def(
      "run_batch",
      [](const std::vector<Scenario>& scenarios, int threads) {
        if (threads < 1) throw py::value_error("threads: must be at least 1");
        std::vector<RunSummary> summaries(scenarios.size());
        std::vector<std::string> errors(scenarios.size());
        {
          py::gil_scoped_release release;
          std::atomic<std::size_t> next{0};
          auto work = [&] {
            for (std::size_t k; (k = next.fetch_add(1)) < scenarios.size();) {
              try {
                Simulator sim(scenarios[k]);
                summaries[k] = sim.run(nullptr);
              } catch (const std::exception& e) {
                errors[k] = e.what();
              }
            }
          };
          std::vector<std::thread> pool;
          const int n = std::min<int>(threads, static_cast<int>(scenarios.size()));
          for (int t = 1; t < n; ++t) pool.emplace_back(work);
          work();
          for (auto& th : pool) th.join();
        }
        py::list out;
        for (std::size_t k = 0; k < scenarios.size(); ++k) {
          if (!errors[k].empty()) {
            py::dict d;
            d["outcome"] = py::none();
            d["error"] = errors[k];
            out.append(d);
          } else {
            out.append(summary_dict(summaries[k]));
          }
        }
        return out;
      },
      "scenarios"_a, "threads"_a = 1,
      "Run many scenarios in one call on `threads` threads with the GIL released; a run that raises gives "
      "{'outcome': None, 'error': message}.");
  py::class_<Simulator>(m, "Simulator", "Step-by-step access to the closed loop.")
      .def(py::init<Scenario>(), "scenario"_a)
      .def("step", &Simulator::step, "One step; False once the run has ended.")
      .def_property_readonly("time", &Simulator::time)
      .def_property_readonly("phase", &Simulator::phase)
      .def_property_readonly("outcome", [](const Simulator& s) { return std::string(outcome_name(s.outcome())); })
      .def_property_readonly("attacker_positions", [](const Simulator& s) { return s.state().attacker_r; })
      .def_property_readonly("attacker_velocities", [](const Simulator& s) { return s.state().attacker_v; })
      .def_property_readonly("defender_positions", [](const Simulator& s) { return s.state().defender_r; })
      .def_property_readonly("defender_velocities", [](const Simulator& s) { return s.state().defender_v; })
      .def_property_readonly("derived", &Simulator::derived)
      .def(
          "set_defenders",
          [](Simulator& s, const py::object& r, const py::object& v) {
            const PointsArg ra = points("r", r), va = points("v", v);
            s.set_defenders(ra.view, va.view);
          },
          "r"_a, "v"_a, "Replace the defenders' states (measured ones) before the next step.")
      .def(
          "set_attackers",
          [](Simulator& s, const py::object& r, const py::object& v) {
            const PointsArg ra = points("r", r), va = points("v", v);
            s.set_attackers(ra.view, va.view);
          },
          "r"_a, "v"_a, "Replace the attackers' states (measured ones) before the next step.")
      .def_property_readonly("defender_controls", [](const Simulator& s) { return s.defender_controls(); })
      .def_property_readonly("attacker_controls", [](const Simulator& s) { return s.attacker_controls(); })
      .def_property_readonly("ratios", [](const Simulator& s) { return s.ratios(); })
      .def_property_readonly("reason", [](const Simulator& s) { return s.summary().reason; })
      .def_property_readonly("strings", [](const Simulator& s) { return s.defense().edges(); },
                             "The one net's strings in role order (all False once teams took over)")
      .def_property_readonly("teams_active", &Simulator::teams_active,
                             "True once the swarm split and one team per swarm took over from the one net")
      .def_property_readonly("string_pairs", [](const Simulator& s) {
        std::vector<std::pair<int, int>> out;
        for (const auto& e : (s.teams_active() ? s.teams().strings() : s.defense().strings())) out.push_back(e);
        return out;
      }, "Every string of every net as (defender, defender)")
      .def_property_readonly("defender_teams", [](const Simulator& s) {
        std::vector<int> out(static_cast<std::size_t>(s.state().defender_r.rows()), s.teams_active() ? -1 : 0);
        for (const MultiDefense::Member& m : s.teams().members())
          for (int j : m.defenders) out[static_cast<std::size_t>(j)] = m.id;
        return out;
      }, "Each defender's team (0: the one net; -1: in no team)")
      .def_property_readonly("roles", [](const Simulator& s) { return s.defense().roles(); })
      .def_property_readonly("acom", [](const Simulator& s) { return s.defense().acom(); })
      .def_property_readonly("formation_center", [](const Simulator& s) { return s.defense().formation_center(); },
                             "The StringNet formation's centre: the ACoM, held where the net clears P")
      .def("summary", [](Simulator& s) {
        RunSummary r = s.summary();
        r.t_final = s.time();
        const std::optional<double> herded = r.phase_times.herded;  // the simulator's own, not the defense's
        r.phase_times = s.phase_times();
        r.phase_times.herded = herded;
        s.plan_into(r);
        return summary_dict(r);
      }, "The run so far, as stringnet run reports it.");
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "stringnet's C++ core (private; use the stringnet package).";
  py::register_exception<ParameterError>(m, "ParameterError", PyExc_ValueError);
  bind_params(m);
  bind_blocks(m);
  bind_simulation(m);
}
