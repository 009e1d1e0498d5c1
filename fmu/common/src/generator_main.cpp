// The generator executable of one FMU: `<name>_mdgen <dir>` writes <dir>/modelDescription.xml
// and <dir>/documentation/index.html from the model's variable table. Exit status 1 with a
// message naming the problem if the table breaks an FMI 2.0 rule.
#include <filesystem>
#include <fstream>
#include <iostream>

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

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: " << argv[0] << " OUTPUT_DIR\n";
    return 2;
  }
  try {
    const ff::fmi::ModelDescription& md = ff::fmi::modelDescription();
    const std::filesystem::path dir = argv[1];
    writeFile(dir / "modelDescription.xml", ff::fmi::modelDescriptionXml(md));
    writeFile(dir / "documentation" / "index.html", ff::fmi::documentationHtml(md));
  } catch (const std::exception& e) {
    std::cerr << argv[0] << ": error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
