// The generator executable of one FMU: `<name>_mdgen <dir> [SOURCE_LIST]` writes
// <dir>/modelDescription.xml and <dir>/documentation/index.html from the model's variable table;
// SOURCE_LIST (one path a line, relative to the FMU's sources/) becomes <SourceFiles>. Exit
// status 1 with a message naming the problem if the table breaks an FMI 2.0 rule.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "generator.hpp"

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
  if (argc != 2 && argc != 3) {
    std::cerr << "usage: " << argv[0] << " OUTPUT_DIR [SOURCE_LIST]\n";
    return 2;
  }
  try {
    const ff::fmi::ModelDescription& md = ff::fmi::modelDescription();
    const std::filesystem::path dir = argv[1];
    const std::vector<std::string> sources =
        argc == 3 ? readLines(argv[2]) : std::vector<std::string>{};
    writeFile(dir / "modelDescription.xml", ff::fmi::modelDescriptionXml(md, sources));
    writeFile(dir / "documentation" / "index.html", ff::fmi::documentationHtml(md));
  } catch (const std::exception& e) {
    std::cerr << argv[0] << ": error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
