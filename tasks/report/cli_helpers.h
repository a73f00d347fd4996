#pragma once
// Small helpers the fpsflow commands share (run, plot, compare, ensemble, batch).
#include <filesystem>
#include <string>

namespace fps::tasks {

// The whole of s as a finite number (strtod syntax); false for "", trailing text, inf or nan.
bool ParseNumber(const std::string& s, double* v);

// Writes text to p as p.part, then renames it to p, so a reader never sees half a file. Throws
// std::runtime_error when the file cannot be written.
void WriteFileAtomically(const std::filesystem::path& p, const std::string& text);

// The first executable regular file `program` in the directories of $PATH (an empty entry is the
// current directory), or "".
std::string FindOnPath(const std::string& program);

// Runs `exe -f png -o png svg` (rsvg-convert) and waits; its exit status, or -1 when it could not
// be started or did not exit normally.
int SvgToPng(const std::string& exe, const std::string& svg, const std::string& png);

}  // namespace fps::tasks
