// String barriers: the segment between two defenders, and an agent's projection on
// it (r_bs, v_bs of eq. att_flock_control3).
#pragma once

#include <cstdint>
#include <vector>

#include "stringnet/types.hpp"

namespace stringnet {

// The projection of a point on a string, with the string's parameter t in [0, 1]
// (0 at the first defender, 1 at the second).
struct StringPoint {
  MovingPoint point;
  double t = 0.0;
};

// Nearest point of the segment [end0, end1] to r. Its velocity is that of the
// string's material point at t, (1 - t) v0 + t v1, the string moving rigidly with
// (linearly between) its two defenders. A degenerate segment (end0 = end1) gives t = 0.
StringPoint string_agent(const MovingPoint& end0, const MovingPoint& end1, const Vec2& r);

}  // namespace stringnet

namespace stringnet {

// A string as a physical barrier to an attacker's body, a disc of radius rho_a (the
// paper: "a barrier through which the attackers cannot escape"; the strings never
// restrict the defenders). A contact is the attacker's centre ending a step within
// rho_a of the string, or crossing it during the step. The attacker is put back on
// the side it belongs to, at rho_a from the string, moved along the string's normal
// only (no penetration), and the part of its velocity relative to the string's
// material point that points into the string is removed (an inelastic contact).
struct StringContact {
  bool contact = false;
  MovingPoint attacker;       // the attacker after the contact
  double normal_speed = 0.0;  // its closing speed into the string, removed: the impulse per unit mass [m/s]
};

// `before` and `after` are the string's ends at the start and end of the step (their
// velocities at the end), the attacker's start position and end state, and `side`
// (+1 or -1) the side of the line end0 -> end1 (sign of the cross product) that the
// attacker belongs on. A string of zero length (its defenders coincident, a
// collision) makes no contact.
StringContact string_contact(const Vec2& end0_before, const Vec2& end1_before, const MovingPoint& end0,
                             const MovingPoint& end1, const Vec2& attacker_before, const MovingPoint& attacker,
                             double radius, int side);

// Did the attacker's center cross the string during the step? Every point moves
// linearly from its start to its end position; the crossing is a sign change of the
// (quadratic in time) cross product between the string and the attacker, at a time
// when the attacker's projection falls within the string.
bool crosses_string(const Vec2& a0, const Vec2& a1, const Vec2& p0, const Vec2& p0_end, const Vec2& q0,
                    const Vec2& q0_end);

// A string of the net for the contact physics: its edge index (strings in role order,
// edge k joins roles k and k + 1) and the defenders at its ends.
struct BarrierString {
  int edge = 0;
  int end0 = 0, end1 = 1;
};

// Attacker-string contacts, for sizing a real net.
struct ContactStats {
  long contacts = 0;              // contacts begun (one lasts until the attacker is rho_a clear)
  double max_normal_speed = 0.0;  // largest closing speed at the start of a contact [m/s]
  // Per edge: the largest impulse per unit mass of one step of contact [m/s].
  std::vector<double> max_impulse;
};

// What the barrier physics keeps from step to step.
struct BarrierContacts {
  int edges = 0;
  std::vector<std::uint8_t> touching;  // [attacker][edge]: in contact now
  ContactStats stats;

  BarrierContacts() = default;
  BarrierContacts(Eigen::Index attackers, int edges);
};

// One step of barrier physics, after the dynamics are integrated: every attacker that
// reached a string during the step is stopped at it (string_contact), a few passes so
// that one pushed off a string onto its neighbour near a corner is stopped too. The side
// an attacker belongs on is where it was at the start of the step (on the line itself:
// the side of the defenders' centroid, the net's inside). `*_before` are the positions
// at the start of the step; the attackers' end states are changed in place.
void stop_at_strings(const std::vector<BarrierString>& strings, const Points& defenders_before,
                     const Points& defender_r, const Points& defender_v, const Points& attackers_before,
                     Points& attacker_r, Points& attacker_v, double radius, BarrierContacts& contacts);

// The side (+1 or -1) of the line end0 -> end1 that `r` lies on; 0 on the line.
int side_of(const Vec2& end0, const Vec2& end1, const Vec2& r);

// Is r inside the closed polygon (vertices in order, either orientation)? The winding
// number, so that a polygon that folds over itself still counts what it encloses.
bool inside_polygon(const std::vector<Vec2>& vertices, const Vec2& r);

}  // namespace stringnet
