// cpp/tests/seven_link_urdf.hpp: a URDF the URDF robot tests write themselves (never a copied robot
// file): a 7-link serial arm with a continuous joint, so that Pinocchio's nq (8) differs from nv (7).
#pragma once

#include <string>

/// A 7-link serial arm, axes alternating z and y, joint 5 continuous.
inline std::string seven_link_urdf() {
  std::string s = "<?xml version=\"1.0\"?>\n<robot name=\"seven\">\n<link name=\"base\"/>\n";
  for (int i = 1; i <= 7; ++i) {
    const double m = 2.0 - 0.2 * i, l = 0.3 - 0.02 * i;
    s += "<link name=\"l" + std::to_string(i) + "\"><inertial><origin xyz=\"0 0 " + std::to_string(l / 2) +
         "\"/><mass value=\"" + std::to_string(m) + "\"/><inertia ixx=\"" + std::to_string(0.01 * m) + "\" iyy=\"" +
         std::to_string(0.012 * m) + "\" izz=\"" + std::to_string(0.008 * m) +
         "\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n";
    const std::string type = i == 5 ? "continuous" : "revolute";
    const std::string limit = i == 5 ? "" : "<limit lower=\"-3\" upper=\"3\" effort=\"50\" velocity=\"5\"/>";
    s += "<joint name=\"j" + std::to_string(i) + "\" type=\"" + type + "\"><parent link=\"" +
         (i == 1 ? std::string("base") : "l" + std::to_string(i - 1)) + "\"/><child link=\"l" + std::to_string(i) +
         "\"/><origin xyz=\"0 0 " + std::to_string(i == 1 ? 0.0 : 0.3 - 0.02 * (i - 1)) + "\"/><axis xyz=\"" +
         (i % 2 ? "0 0 1" : "0 1 0") + "\"/>" + limit + "<dynamics damping=\"0.1\" friction=\"0.05\"/></joint>\n";
  }
  return s + "</robot>\n";
}
