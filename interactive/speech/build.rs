//! Links Debian's libpocketsphinx (and sphinxbase, which it needs) only when the
//! `pocketsphinx` feature is on; without it nothing native is linked.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=ROBOTC_POCKETSPHINX_LIBDIR");
    if std::env::var_os("CARGO_FEATURE_POCKETSPHINX").is_none() {
        return;
    }
    let mut dirs: Vec<String> = Vec::new();
    if let Ok(d) = std::env::var("ROBOTC_POCKETSPHINX_LIBDIR") {
        dirs.push(d);
    }
    dirs.extend(
        [
            "/usr/lib/x86_64-linux-gnu",
            "/usr/lib/aarch64-linux-gnu",
            "/usr/lib",
            "/usr/local/lib",
        ]
        .map(String::from),
    );
    let found = dirs
        .iter()
        .find(|d| std::path::Path::new(d).join("libpocketsphinx.so").exists());
    match found {
        Some(d) => println!("cargo:rustc-link-search=native={d}"),
        None => println!(
            "cargo:warning=libpocketsphinx.so not found in {}; install Debian's libpocketsphinx-dev \
             (apt-get install libpocketsphinx-dev) or set ROBOTC_POCKETSPHINX_LIBDIR",
            dirs.join(", ")
        ),
    }
    println!("cargo:rustc-link-lib=dylib=pocketsphinx");
    println!("cargo:rustc-link-lib=dylib=sphinxbase");
}
