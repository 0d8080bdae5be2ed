//! Compiles the C logger bridge (src/log_bridge.c): the one piece of C in the layer, because the
//! model's logger calls a C-variadic FMI 2.0-style callback, which stable Rust cannot define.

fn main() {
    cc::Build::new()
        .file("src/log_bridge.c")
        .warnings(true)
        .compile("lugre_fmi3_log_bridge");
    println!("cargo:rerun-if-changed=src/log_bridge.c");
}
