// Shared body of the reader fuzz targets: the readers take paths, so the bytes go to a per-process
// temporary file with the format's extension.
#pragma once

#include "core/errors.h"
#include "core/io.h"
#include "core/repair.h"

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

namespace qc::fuzz {

inline int read_and_repair(const uint8_t* data, size_t size, const char* ext) {
  static const std::string path = "/tmp/qc-fuzz-" + std::to_string(::getpid()) + ext;
  if (FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  } else {
    return 0;
  }
  try {
    RawMesh raw = read_raw_mesh(path);
    if (raw.points.size() < 100000 && raw.faces.size() < 100000) {
      RepairReport report;
      PolyMesh mesh = build_polymesh(raw, &report);
      (void)mesh;
    }
  } catch (const InputError&) {
    // Expected outcome for malformed input.
  }
  return 0;
}

}  // namespace qc::fuzz
