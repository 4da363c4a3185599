// Writes a bench report: JSON (schema in README.md), a markdown table, and gnuplot data and scripts for
// log-log plots of error against time per method.
#pragma once

#include <string>

#include "bench_types.h"

namespace fdvr {

MachineInfo probe_machine();  // date, CPU model from /proc/cpuinfo, OpenMP threads, compiler

std::string report_json(const BenchReport& r);
std::string report_markdown(const BenchReport& r);

// Writes report.json, report.md and, per scene/backend/size with errors, plot-*.dat and plot-*.gp into
// out_dir; runs gnuplot on each script when it is installed. Returns the number of plots drawn.
int write_report(const BenchReport& r, const std::string& out_dir);

}  // namespace fdvr
