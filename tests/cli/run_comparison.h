// Comparing two training runs that should agree up to float rounding (the data-parallel tests:
// distributed_test.cc, distributed_baselines_test.cc): weights by their RMS difference, logs column
// by column.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "rsd/core/atomic_file.h"

namespace rsd::testing {

// Root mean square of a − b over all weights.
inline double RmsDifference(const std::vector<float>& a, const std::vector<float>& b) {
  EXPECT_EQ(a.size(), b.size());
  double sum = 0;
  const size_t n = std::min(a.size(), b.size());
  for (size_t i = 0; i < n; ++i) sum += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
  return std::sqrt(sum / static_cast<double>(std::max<size_t>(n, 1)));
}

// train_log.csv's loss columns, row by row: the step column and steps_per_s (a timing) left out.
inline std::vector<std::vector<double>> LossColumns(const std::filesystem::path& log) {
  std::istringstream in(core::ReadFile(log));
  std::string line;
  std::getline(in, line);
  std::vector<bool> keep;
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ',');) keep.push_back(!keep.empty() && name != "steps_per_s");
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream cells(line);
    size_t column = 0;
    for (std::string cell; std::getline(cells, cell, ','); ++column) {
      if (column < keep.size() && keep[column]) row.push_back(std::stod(cell));
    }
    rows.push_back(row);
  }
  return rows;
}

// Every logged loss of two runs agrees to `relative` (plus 1e-6 absolute, for values near zero).
inline void ExpectSameLosses(const std::filesystem::path& log_a, const std::filesystem::path& log_b, size_t rows,
                             double relative) {
  const auto a = LossColumns(log_a), b = LossColumns(log_b);
  ASSERT_EQ(a.size(), rows);
  ASSERT_EQ(a.size(), b.size());
  for (size_t r = 0; r < a.size(); ++r) {
    ASSERT_EQ(a[r].size(), b[r].size());
    for (size_t c = 0; c < a[r].size(); ++c) {
      EXPECT_NEAR(a[r][c], b[r][c], relative * std::fabs(a[r][c]) + 1e-6) << "log row " << r << " column " << c;
    }
  }
}

}  // namespace rsd::testing
