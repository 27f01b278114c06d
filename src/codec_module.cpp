// Finds and loads the OpenImageIO module (codec_module.hpp).
#include "codec_module.hpp"

#include <dlfcn.h>
#include <elf.h>
#include <fcntl.h>
#include <link.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <mutex>

namespace bumpkit::detail {
namespace {

constexpr const char* kModuleFile = "bumpkit_oiio.so";

bool is_file(const std::string& path) {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

// The folder of the object (program or shared library) holding this code.
std::string own_folder() {
    Dl_info info{};
    if (::dladdr(reinterpret_cast<void*>(&own_folder), &info) == 0 || info.dli_fname == nullptr)
        return {};
    std::string file = info.dli_fname;
    // The main program's name comes back as it was started (bare, or
    // relative): ask the kernel for its absolute path.
    if (file.empty() || file.front() != '/') {
        char buf[4096];
        const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
        if (n <= 0) return {};
        file.assign(buf, static_cast<std::size_t>(n));
    }
    const auto slash = file.find_last_of('/');
    return slash == std::string::npos ? std::string(".") : file.substr(0, slash);
}

struct Loaded {
    std::once_flag once;
    codec::CodecModule* module = nullptr;
    std::string error;
    bool loaded = false;
};

Loaded& loaded_state() {
    static Loaded s;
    return s;
}

std::string dl_error() {
    const char* e = ::dlerror();
    return e != nullptr ? codec::one_line(e) : std::string("unknown dlopen error");
}

}  // namespace

std::vector<std::string> oiio_module_candidates() {
    if (const char* env = std::getenv("BUMPKIT_OIIO_MODULE"); env != nullptr && *env != '\0')
        return {env};
    std::vector<std::string> out;
    auto add = [&](const std::string& p) {
        for (const std::string& q : out)
            if (q == p) return;
        out.push_back(p);
    };
    if (const std::string here = own_folder(); !here.empty()) {
        add(here + "/" + kModuleFile);
        add(here + "/bumpkit/" + kModuleFile);
        add(here + "/../lib/bumpkit/" + kModuleFile);
        add(here + "/../" BUMPKIT_INSTALL_LIBDIR "/bumpkit/" + kModuleFile);
    }
    add(std::string(BUMPKIT_INSTALL_FULL_LIBDIR "/bumpkit/") + kModuleFile);
    add(std::string(BUMPKIT_BUILD_MODULE_DIR "/") + kModuleFile);
    return out;
}

std::string oiio_module_path() {
    for (const std::string& p : oiio_module_candidates())
        if (is_file(p)) return p;
    return {};
}

codec::CodecModule* oiio_module(std::string& error) {
    Loaded& s = loaded_state();
    std::call_once(s.once, [&s] {
        const std::string path = oiio_module_path();
        if (path.empty()) {
            const auto candidates = oiio_module_candidates();
            s.error = "the OpenImageIO module is missing (looked for " + candidates.front() +
                      (candidates.size() > 1
                           ? " and " + std::to_string(candidates.size() - 1) + " more places)"
                           : std::string(")"));
            return;
        }
        void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (handle == nullptr) {
            s.error = "the OpenImageIO module cannot be loaded: " + path + ": " + dl_error();
            return;
        }
        using Entry = codec::CodecModule* (*)(int);
        auto entry = reinterpret_cast<Entry>(::dlsym(handle, "bumpkit_oiio_module"));
        if (entry == nullptr) {
            s.error = "the OpenImageIO module is broken: " + path + ": " + dl_error();
            return;
        }
        s.module = entry(codec::kInterfaceVersion);
        if (s.module == nullptr) {
            s.error = "the OpenImageIO module is of another bumpkit build: " + path;
            return;
        }
        s.loaded = true;  // never unloaded: its decoders may be alive at exit
    });
    if (s.module == nullptr) error = s.error;
    return s.module;
}

bool oiio_module_loaded() noexcept {
    return loaded_state().loaded;
}

std::string elf_build_id(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return {};
    struct Close {
        int fd;
        ~Close() { ::close(fd); }
    } close_fd{fd};
    auto read_at = [fd](void* dst, std::size_t n, std::uint64_t off) {
        return ::pread(fd, dst, n, static_cast<off_t>(off)) == static_cast<ssize_t>(n);
    };
    ElfW(Ehdr) eh{};
    if (!read_at(&eh, sizeof eh, 0) || std::memcmp(eh.e_ident, ELFMAG, SELFMAG) != 0 ||
        eh.e_ident[EI_CLASS] != (sizeof(void*) == 8 ? ELFCLASS64 : ELFCLASS32) ||
        eh.e_phentsize != sizeof(ElfW(Phdr)) || eh.e_phnum > 256)
        return {};
    for (unsigned i = 0; i < eh.e_phnum; ++i) {
        ElfW(Phdr) ph{};
        if (!read_at(&ph, sizeof ph, eh.e_phoff + i * sizeof ph)) return {};
        if (ph.p_type != PT_NOTE || ph.p_filesz > (1u << 16)) continue;
        std::vector<unsigned char> notes(ph.p_filesz);
        if (!read_at(notes.data(), notes.size(), ph.p_offset)) return {};
        const unsigned char* p = notes.data();
        const unsigned char* end = p + notes.size();
        while (p + sizeof(ElfW(Nhdr)) <= end) {
            ElfW(Nhdr) n;
            std::memcpy(&n, p, sizeof n);
            const unsigned char* name = p + sizeof n;
            const unsigned char* desc = name + ((n.n_namesz + 3) & ~3u);
            if (desc > end || desc + n.n_descsz > end) break;
            if (n.n_type == NT_GNU_BUILD_ID && n.n_namesz == 4 &&
                std::memcmp(name, "GNU", 4) == 0) {
                static const char* digits = "0123456789abcdef";
                std::string id;
                for (unsigned k = 0; k < n.n_descsz; ++k) {
                    id += digits[desc[k] >> 4];
                    id += digits[desc[k] & 15];
                }
                return id;
            }
            p = desc + ((n.n_descsz + 3) & ~3u);
        }
    }
    return {};
}

std::string oiio_module_identity() {
    const std::string path = oiio_module_path();
    if (path.empty()) return "none";
    auto id_of = [](const std::string& file) {
        const std::string id = elf_build_id(file);
        return id.empty() ? std::string("unknown") : id;
    };
    std::vector<std::string> ids{id_of(path)};
    // The OpenImageIO libraries the module was linked with (their paths
    // compiled in, ':'-separated): an upgraded OIIO is a new identity too.
    const std::string libs = BUMPKIT_OIIO_LIBRARIES;
    for (std::size_t at = 0; at < libs.size();) {
        std::size_t end = libs.find(':', at);
        if (end == std::string::npos) end = libs.size();
        if (libs[at] == '/') ids.push_back(id_of(libs.substr(at, end - at)));
        at = end + 1;
    }
    std::string text = "module";
    for (const std::string& id : ids)
        text.append(" ").append(id);
    return text;
}

}  // namespace bumpkit::detail
