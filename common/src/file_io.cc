#include "whirl/common/file_io.h"

#include <fstream>
#include <functional>
#include <iterator>
#include <stdexcept>
#include <system_error>

namespace whirl {

std::string ReadTextFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path.string() + ": cannot be read");
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void WriteTextFileAtomically(const std::filesystem::path& path, const std::string& text) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error(path.string() + ": cannot open for writing");
    f << text;
    f.flush();
    if (!f) throw std::runtime_error(path.string() + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error(path.string() + ": cannot write (" + ec.message() + ")");
  }
}

void WriteBinaryFileAtomically(const std::filesystem::path& path, const std::string& bytes) {
  WriteTextFileAtomically(path, bytes);  // written in binary mode either way
}

void WriteFolderWhole(const std::filesystem::path& folder,
                      const std::function<void(const std::filesystem::path&)>& write) {
  namespace fs = std::filesystem;
  if (fs::exists(folder)) {
    throw std::invalid_argument(folder.string() + ": exists already; choose another folder (nothing is overwritten)");
  }
  const fs::path staging = folder.string() + ".partial";
  std::error_code ec;
  fs::remove_all(staging, ec);  // a staging folder an earlier crash left
  fs::create_directories(staging, ec);
  if (ec) throw std::runtime_error(staging.string() + ": cannot make the folder (" + ec.message() + ")");
  try {
    write(staging);
  } catch (...) {
    fs::remove_all(staging, ec);
    throw;
  }
  fs::rename(staging, folder, ec);
  if (ec) {
    throw std::runtime_error(folder.string() + ": cannot rename " + staging.string() + " to it (" + ec.message() +
                             "); what was written is complete in " + staging.string());
  }
}

}  // namespace whirl
