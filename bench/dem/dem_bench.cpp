// dem-bench: the cost of one DEM step of an REV under steady biaxial compression, one core.
//
// Loads an REV, runs `--warmup` steps of CellControl::biaxial(rate, 1) (the contact network is
// then the one of a steady test, with sliding and broken bonds), then times `--steps` steps
// `--repeats` times with std::chrono::steady_clock. Each timed run is split into chunks; the
// touching contacts and the neighbour pairs are counted between chunks, outside the timing, and
// averaged. Prints key=value lines (best and median over the repeats). The wall time
// (steady_clock) is the figure of merit; the thread's CPU time is printed as well, since other
// tenants of a shared machine take the core away for part of a run (cpu_share < 1 then).
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <vector>

#include "cli.hpp"
#include "femdem/dem/cell_control.hpp"
#include "femdem/dem/contact_kernel.hpp"
#include "femdem/dem/error.hpp"
#include "femdem/dem/rev.hpp"
#include "femdem/dem/rev_io.hpp"

namespace {

using namespace femdem::dem;

std::size_t touching_contacts(const RevState& state) {
  std::size_t count = 0;
  for (std::uint8_t flag : state.pair_flags) count += (flag & kTouching) ? 1 : 0;
  return count;
}

// CPU time of this thread: what the step costs when other tenants take the core away.
double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Sample {
  double seconds = 0.0;
  double cpu_seconds = 0.0;
  double contacts = 0.0, pairs = 0.0;
  std::uint64_t list_builds = 0;
};

}  // namespace

int main(int argc, char** argv) {
  femdem::cli::Arguments args(
      "dem-bench",
      "Time the DEM step of an REV under steady biaxial compression on one core.\n"
      "Prints us_per_step (best and median of the repeats), ns_per_contact_step, contacts,\n"
      "pairs, list_builds, state_bytes and time_step as key=value lines.");
  args.option("--rev", "rev.h5", "REV state file (dem-pack)");
  args.option("--steps", "N", "timed steps per repeat", "20000");
  args.option("--warmup", "M", "biaxial steps before timing", "2000");
  args.option("--repeats", "R", "timed repeats (best and median reported)", "5");
  args.option("--rate", "r", "axial compression rate of the biaxial test (REV units)", "1e-3");
  args.option("--chunks", "k", "contacts are counted between k chunks of a timed run", "10");
  args.option("--energy-ledger", "on|off",
              "per-contact energy bookkeeping (off in the Gauss-point REVs of the coupling)", "on");
  args.option("--kernel", "automatic|scalar|avx512",
              "contact loop (same results; default: $FEMDEM_DEM_KERNEL, else automatic = avx512 "
              "where the CPU has it)",
              "");
  args.parse(argc, argv);
  const long long steps = args.integer("--steps");
  const long long warmup = args.integer("--warmup");
  const long long repeats = args.integer("--repeats");
  const long long chunks = args.integer("--chunks");
  const double rate = args.number("--rate");
  if (steps < 1) args.usage_error("--steps must be at least 1");
  if (warmup < 0) args.usage_error("--warmup must not be negative");
  if (repeats < 1) args.usage_error("--repeats must be at least 1");
  if (chunks < 1 || chunks > steps) args.usage_error("--chunks must be in [1, steps]");
  try {
    RevState initial = load_rev(args.required("--rev"));
    const std::string ledger = args.get("--energy-ledger");
    if (ledger != "on" && ledger != "off") args.usage_error("--energy-ledger expects on or off");
    initial.track_energy = ledger == "on";
    try {
      if (!args.get("--kernel").empty())
        set_contact_kernel(contact_kernel_from_string(args.get("--kernel"), "--kernel"));
    } catch (const DemError& e) {
      args.usage_error(e.what());
    }
    std::printf("kernel=%s\n", to_string(active_contact_kernel()).c_str());
    Rev rev(initial);
    const CellControl control = CellControl::biaxial(rate, 1.0);
    const auto warm_start = std::chrono::steady_clock::now();
    rev.advance(control, static_cast<std::uint64_t>(warmup));
    const double warm_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - warm_start).count();

    std::vector<Sample> samples;
    for (long long r = 0; r < repeats; ++r) {
      Sample sample;
      const std::uint64_t builds_before = rev.state().list_builds;
      long long done = 0;
      for (long long c = 0; c < chunks; ++c) {
        const long long chunk = (steps * (c + 1)) / chunks - done;
        sample.contacts += static_cast<double>(touching_contacts(rev.state()));
        sample.pairs += static_cast<double>(rev.state().pair_first.size());
        const double cpu_start = thread_cpu_seconds();
        const auto start = std::chrono::steady_clock::now();
        rev.advance(control, static_cast<std::uint64_t>(chunk));
        sample.seconds +=
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        sample.cpu_seconds += thread_cpu_seconds() - cpu_start;
        done += chunk;
      }
      sample.contacts /= static_cast<double>(chunks);
      sample.pairs /= static_cast<double>(chunks);
      sample.list_builds = rev.state().list_builds - builds_before;
      samples.push_back(sample);
      std::printf(
          "repeat=%lld us_per_step=%.4f cpu_us_per_step=%.4f contacts=%.1f pairs=%.1f "
          "list_builds=%llu\n",
          r, 1e6 * sample.seconds / static_cast<double>(steps),
          1e6 * sample.cpu_seconds / static_cast<double>(steps), sample.contacts, sample.pairs,
          (unsigned long long)sample.list_builds);
    }
    std::vector<Sample> sorted = samples;
    std::sort(sorted.begin(), sorted.end(),
              [](const Sample& a, const Sample& b) { return a.seconds < b.seconds; });
    const Sample& best = sorted.front();
    const Sample& median = sorted[sorted.size() / 2];
    const double us_best = 1e6 * best.seconds / static_cast<double>(steps);
    const double us_median = 1e6 * median.seconds / static_cast<double>(steps);
    double contacts = 0.0, pairs = 0.0;
    std::uint64_t builds = 0;
    for (const Sample& s : samples) {
      contacts += s.contacts;
      pairs += s.pairs;
      builds += s.list_builds;
    }
    contacts /= static_cast<double>(samples.size());
    pairs /= static_cast<double>(samples.size());
    double best_cpu = samples.front().cpu_seconds;
    for (const Sample& s : samples) best_cpu = std::min(best_cpu, s.cpu_seconds);
    const RevState& state = rev.state();
    std::printf("grains=%zu\n", state.size());
    std::printf("steps=%lld\nwarmup=%lld\nrepeats=%lld\n", steps, warmup, repeats);
    std::printf("time_step=%.17g\n", state.time_step);
    std::printf("skin=%.6g\n", state.skin);
    std::printf("us_per_step=%.4f\n", us_best);
    std::printf("us_per_step_median=%.4f\n", us_median);
    std::printf("cpu_us_per_step=%.4f\n", 1e6 * best_cpu / static_cast<double>(steps));
    std::printf("cpu_share=%.3f\n", best.cpu_seconds / best.seconds);
    std::printf("ns_per_contact_step=%.4f\n", 1e3 * us_best / best.contacts);
    std::printf("ns_per_pair_step=%.4f\n", 1e3 * us_best / best.pairs);
    std::printf("cpu_ns_per_contact_step=%.4f\n",
                1e9 * best_cpu / static_cast<double>(steps) / best.contacts);
    std::printf("contacts=%.1f\n", contacts);
    std::printf("pairs=%.1f\n", pairs);
    std::printf("list_builds=%llu\n", (unsigned long long)builds);
    std::printf("steps_per_list_build=%.1f\n",
                builds ? static_cast<double>(steps * repeats) / static_cast<double>(builds) : 0.0);
    std::printf("state_bytes=%zu\n", state.memory_bytes());
    std::printf("warmup_us_per_step=%.4f\n",
                warmup ? 1e6 * warm_seconds / static_cast<double>(warmup) : 0.0);
  } catch (const std::exception& e) {
    std::cerr << "dem-bench: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
