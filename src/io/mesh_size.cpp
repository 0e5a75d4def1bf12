#include "nde5d/io/mesh_size.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

namespace nde5d::io {

namespace {

std::string head_of(const std::filesystem::path& path, size_t bytes) {
  std::ifstream in(path, std::ios::binary);
  std::string text(bytes, '\0');
  in.read(text.data(), static_cast<std::streamsize>(bytes));
  text.resize(static_cast<size_t>(std::max<std::streamsize>(0, in.gcount())));
  return text;
}

// "element face N" in a PLY header.
double ply_faces(const std::string& head) {
  std::istringstream lines(head);
  std::string line;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string keyword, name;
    double count = 0.0;
    words >> keyword;
    if (keyword == "end_header") break;
    if (keyword == "element" && (words >> name >> count) && name == "face") return count;
  }
  return 0.0;
}

// The counts line of an OFF file: "vertices faces edges", after the keyword and comments.
double off_faces(const std::string& head) {
  std::istringstream lines(head);
  std::string line;
  bool keyword = false;
  while (std::getline(lines, line)) {
    const size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::string first;
    if (!(words >> first)) continue;
    if (!keyword && first.find("OFF") != std::string::npos) {
      keyword = true;
      if (!(words >> first)) continue;  // the counts may follow on the keyword's line
    }
    double vertices = 0.0, faces = 0.0;
    std::istringstream counts(line.substr(line.find(first)));
    if (counts >> vertices >> faces) return faces;
    return 0.0;
  }
  return 0.0;
}

}  // namespace

double mesh_file_triangles(const std::filesystem::path& path) {
  std::error_code ec;
  const double size = static_cast<double>(std::filesystem::file_size(path, ec));
  if (ec) return 0.0;
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".ply") return ply_faces(head_of(path, 1 << 16));
  if (ext == ".off") return off_faces(head_of(path, 1 << 16));
  if (ext == ".stl") {
    const std::string head = head_of(path, 84);
    if (head.size() == 84) {
      std::uint32_t n = 0;
      for (int i = 3; i >= 0; --i)
        n = (n << 8) | static_cast<unsigned char>(head[80 + static_cast<size_t>(i)]);
      if (84.0 + 50.0 * n == size) return n;
    }
    return size / 250.0;
  }
  return size / 35.0;
}

}  // namespace nde5d::io
