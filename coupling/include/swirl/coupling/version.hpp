#pragma once
// Version of this build; the commit is read from git at build time (cmake/WriteVersion.cmake).
namespace swirl {
const char* version();
const char* git_commit();
}  // namespace swirl
