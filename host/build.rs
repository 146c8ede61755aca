//! Compiles the C logger shim (`src/logger.c`): the FMI 2.0 logger callback is variadic, which
//! stable Rust cannot define.

fn main() {
    println!("cargo:rerun-if-changed=src/logger.c");
    cc::Build::new()
        .file("src/logger.c")
        .warnings(true)
        .compile("sfmu_host_logger");
}
