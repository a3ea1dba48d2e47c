// Reads the Atoms section of a LAMMPS `write_data` file (atom_style sphere, 2D, tilt 0) into a
// SystemState, so both codes start from the same prepared state. Bench-only code.
#pragma once
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/dem/box.hpp"
#include "common/dem/state.hpp"

namespace sj::bench {

inline dem::SystemState read_lammps_data(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::string line;
  double xlo = 0, xhi = 0, ylo = 0, yhi = 0;
  long natoms = 0;
  struct Atom { long id; double d, x, y; };
  std::vector<Atom> atoms;
  while (std::getline(in, line)) {
    if (line.find(" atoms") != std::string::npos && natoms == 0) natoms = std::stol(line);
    if (line.find("xlo xhi") != std::string::npos) std::istringstream(line) >> xlo >> xhi;
    if (line.find("ylo yhi") != std::string::npos) std::istringstream(line) >> ylo >> yhi;
    if (line.rfind("Atoms", 0) == 0) {
      std::getline(in, line);  // blank
      while ((long)atoms.size() < natoms && std::getline(in, line)) {
        if (line.empty()) continue;
        std::istringstream ls(line);
        Atom a;
        int type;
        double density, z;
        ls >> a.id >> type >> a.d >> density >> a.x >> a.y >> z;
        atoms.push_back(a);
      }
    }
  }
  if ((long)atoms.size() != natoms || natoms == 0) throw std::runtime_error("bad data file " + path);
  if (std::abs((xhi - xlo) - (yhi - ylo)) > 1e-9) throw std::runtime_error("box is not square");
  dem::SystemState s;
  dem::resize_state(s, size_t(natoms));
  s.L = xhi - xlo;
  dem::LeesEdwardsBox box(s.L, 0.0);
  // LAMMPS ids are 1..N in any order: disk i of ours is atom id i+1.
  for (const auto& a : atoms) {
    const size_t i = size_t(a.id - 1);
    s.x[i] = a.x - xlo;
    s.y[i] = a.y - ylo;
    box.wrap(s.x[i], s.y[i]);
    s.diameter[i] = a.d;
  }
  return s;
}

}  // namespace sj::bench
