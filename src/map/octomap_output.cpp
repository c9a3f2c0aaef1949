#include "vantage/map/detail/octomap_output.h"

#include <cstdio>
#include <iostream>
#include <regex>
#include <sstream>

#include <fcntl.h>
#include <unistd.h>

namespace vantage::map::detail {

namespace {

std::mutex& captureMutex() {
  static std::mutex m;
  return m;
}

void flushAll() {
  std::cout.flush();
  std::cerr.flush();
  std::fflush(stdout);
  std::fflush(stderr);
}

void writeAll(int fd, const std::string& text) {
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n <= 0) return;  // nowhere to write it: the original stream is gone
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}

}  // namespace

std::string withoutOctomapProgress(const std::string& text) {
  // The debug lines of liboctomap's AbstractOcTree, AbstractOccupancyOcTree and
  // OccupancyOcTreeBase read/write functions, as printed (one of them without its newline).
  static const std::regex progress(
      R"(^(\s*done\.|Reading (binary )?octree type .*|Done \(\d+ nodes\)|Writing \d+ nodes to output stream\.\.\.( done\.)?|(writing|reading) -?\d+ nodes (to|from) binary file\.\.\.( done\.)?)\s*$)");
  std::istringstream in(text);
  std::string line, out;
  while (std::getline(in, line)) {
    // " done." follows "Writing N nodes to output stream..." on the same line.
    if (std::regex_match(line, progress)) continue;
    out += line;
    out += '\n';
  }
  if (!text.empty() && text.back() != '\n' && !out.empty()) out.pop_back();
  return out;
}

OctomapOutputCapture::OctomapOutputCapture() : lock_(captureMutex()) {
  flushAll();
  divert(out_, STDOUT_FILENO);
  divert(err_, STDERR_FILENO);
}

void OctomapOutputCapture::divert(Diverted& d, int fd) {
  d.fd = fd;
  std::FILE* tmp = std::tmpfile();
  if (!tmp) return;
  d.file = ::dup(::fileno(tmp));
  std::fclose(tmp);  // the duplicate keeps the (already unlinked) file open
  if (d.file < 0) return;
  d.saved = ::dup(fd);
  if (d.saved < 0 || ::dup2(d.file, fd) < 0) {
    if (d.saved >= 0) ::close(d.saved);
    ::close(d.file);
    d.saved = d.file = -1;
  }
}

std::string OctomapOutputCapture::restore(Diverted& d) {
  std::string text;
  if (d.saved < 0) return text;
  ::dup2(d.saved, d.fd);
  ::close(d.saved);
  d.saved = -1;
  if (::lseek(d.file, 0, SEEK_SET) == 0) {
    char buf[4096];
    ssize_t n;
    while ((n = ::read(d.file, buf, sizeof buf)) > 0) text.append(buf, static_cast<std::size_t>(n));
  }
  ::close(d.file);
  d.file = -1;
  return text;
}

std::string OctomapOutputCapture::takeMessages() {
  if (done_) return "";
  done_ = true;
  flushAll();
  const std::string out = withoutOctomapProgress(restore(out_));
  const std::string err = withoutOctomapProgress(restore(err_));
  writeAll(STDOUT_FILENO, out);
  return err;
}

OctomapOutputCapture::~OctomapOutputCapture() {
  if (!done_) writeThrough(takeMessages());
}

void writeThrough(const std::string& messages) {
  writeAll(STDERR_FILENO, messages);
}

std::string octomapSaid(const std::string& messages) {
  std::string text;
  for (char c : messages) {
    if (c == '\n' || c == '\r') c = ' ';
    if (c == ' ' && (text.empty() || text.back() == ' ')) continue;
    text += c;
  }
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text.empty() ? "" : " (OctoMap said: " + text + ")";
}

}  // namespace vantage::map::detail
