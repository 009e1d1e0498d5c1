// The generator executable of one FMU: `<name>_mdgen <dir> [SOURCE_LIST] [--joints N]` writes
// <dir>/modelDescription.xml and <dir>/documentation/index.html from the model's variable table
// (the build's, or a robot model's for an arm of N joints); SOURCE_LIST (one path a line,
// relative to the FMU's sources/) becomes <SourceFiles>. `<name>_mdgen --joint-counts` prints
// "min max build" (0 0 0 for a model without a robot). Exit status 1 with a message naming the
// problem if the table breaks an FMI 2.0 rule or the model takes no such count.
// `<name>_mdgen --fmi3 <dir> [--joints N]` writes the FMI 3.0 modelDescription.xml of the same
// table (DESIGN §19; its sources are listed in sources/buildDescription.xml) and the same
// documentation/index.html; `--me` instead the FMI 2.0 Model Exchange one of a model with
// continuous states (the plant).
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "freefloat/fmi/registration.hpp"
#include "generator.hpp"
#include "me_table.hpp"

namespace {

void writeFile(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  // Write beside, then rename: a concurrent reader never sees half a file.
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  std::filesystem::rename(tmp, path);
}

std::vector<std::string> readLines(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(line);
  return lines;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.size() == 1 && args[0] == "--joint-counts") {
    const ff::fmi::JointCounts c = ff::fmi::jointCounts();
    std::cout << c.min << ' ' << c.max << ' ' << c.build << '\n';
    return 0;
  }
  bool fmi3 = false, me = false;
  if (!args.empty() && (args[0] == "--fmi3" || args[0] == "--me")) {
    (args[0] == "--me" ? me : fmi3) = true;
    args.erase(args.begin());
  }
  int joints = 0;
  if (args.size() >= 2 && args[args.size() - 2] == "--joints") {
    joints = std::atoi(args.back().c_str());
    if (joints <= 0) {
      std::cerr << argv[0] << ": error: --joints " << args.back() << " is not a joint count\n";
      return 2;
    }
    args.resize(args.size() - 2);
  }
  if (args.size() != 1 && (args.size() != 2 || fmi3 || me)) {
    std::cerr << "usage: " << argv[0] << " OUTPUT_DIR [SOURCE_LIST] [--joints N]\n"
              << "       " << argv[0] << " --fmi3|--me OUTPUT_DIR [--joints N]\n"
              << "       " << argv[0] << " --joint-counts\n";
    return 2;
  }
  try {
    const ff::fmi::ModelDescription& md = ff::fmi::modelDescription(joints);
    const std::filesystem::path dir = args[0];
    const std::vector<std::string> sources =
        args.size() == 2 ? readLines(args[1]) : std::vector<std::string>{};
    const ff::fmi::ModelDescription& table = me ? ff::fmi::withContinuousStates(md) : md;
    writeFile(dir / "modelDescription.xml", fmi3 ? ff::fmi::modelDescriptionXml3(md)
                                                 : ff::fmi::modelDescriptionXml(table, sources));
    writeFile(dir / "documentation" / "index.html", ff::fmi::documentationHtml(md));
  } catch (const std::exception& e) {
    std::cerr << argv[0] << ": error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
