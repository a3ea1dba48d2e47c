// /series writer and reader; the column list is written once here and used both ways.
#include "common/h5/series_io.hpp"

#include <string>

namespace sj::h5 {
namespace {

struct Column {
  const char* name;
  double dem::SeriesRow::*member;
  bool optional;  // absent in files of older versions: reads as 0
};

constexpr Column kColumns[] = {
    {"strain", &dem::SeriesRow::strain, false},
    {"time", &dem::SeriesRow::time, false},
    {"S", &dem::SeriesRow::S, false},
    {"P", &dem::SeriesRow::P, false},
    {"S_kin", &dem::SeriesRow::S_kin, false},
    {"P_kin", &dem::SeriesRow::P_kin, false},
    {"kinetic_energy", &dem::SeriesRow::kinetic_energy, false},
    {"z", &dem::SeriesRow::z, false},
    // S of each block's last sample (QS: its last relaxed state): the jammed fraction of a job
    // resumed from a checkpoint is counted from it.
    {"S_end", &dem::SeriesRow::S_end, true},
    // Contact number without rattlers; QS relaxation cost and quality per block (0 for SL).
    {"z_nr", &dem::SeriesRow::z_nr, true},
    {"relax_steps", &dem::SeriesRow::relax_steps, true},
    {"relax_steps_max", &dem::SeriesRow::relax_steps_max, true},
    {"residual_force", &dem::SeriesRow::residual_force, true},
};

std::string column_list() {
  std::string s;
  for (const auto& c : kColumns) {
    if (!s.empty()) s.push_back(',');
    s.append(c.name);
  }
  return s;
}

}  // namespace

void write_series_group(Group& root, const std::vector<dem::SeriesRow>& series) {
  Group g = root.create_group("series");
  const uint64_t rows = series.size();
  g.set_attr("rows", int64_t(rows));
  g.set_attr("columns", column_list());
  std::vector<double> col(rows);
  for (const auto& c : kColumns) {
    for (uint64_t r = 0; r < rows; ++r) col[r] = series[r].*c.member;
    g.write_f64(c.name, col, {rows});
  }
}

std::vector<dem::SeriesRow> read_series_group(const Group& root) {
  Group g = root.open_group("series");
  std::vector<dem::SeriesRow> rows;
  bool first = true;
  for (const auto& c : kColumns) {
    if (c.optional && !g.has(c.name)) continue;
    Array<double> a = g.read_f64(c.name, 1);
    if (first) {
      rows.resize(a.dims[0]);
      first = false;
    } else if (a.dims[0] != rows.size()) {
      throw H5Error("dataset " + g.name() + "/" + c.name + " has " + std::to_string(a.dims[0]) +
                    " rows, but " + g.name() + "/strain has " + std::to_string(rows.size()));
    }
    for (size_t r = 0; r < rows.size(); ++r) rows[r].*c.member = a.data[r];
  }
  return rows;
}

}  // namespace sj::h5
