//! What this build is: version, vector features compiled in, cores, kernel variants.

use lbrmt_kernels::Variant;

/// The crate version.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The x86 vector features this build was compiled with (`-C target-cpu=native` in
/// `.cargo/config.toml` decides them, since `wide` picks instructions at compile time).
pub fn vector_features() -> Vec<&'static str> {
    let mut features = Vec::new();
    macro_rules! probe {
        ($($name:tt),*) => {
            $(if cfg!(target_feature = $name) { features.push($name); })*
        };
    }
    probe!(
        "sse2", "sse4.2", "avx", "avx2", "fma", "avx512f", "avx512dq", "avx512vl", "neon"
    );
    features
}

/// Cores available to this process.
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// `items` joined by ", ", wrapped before `width` columns, continuation lines indented
/// by `indent` spaces.
fn wrap_list(items: &[String], indent: usize, width: usize) -> String {
    let mut out = String::new();
    let mut column = indent;
    for (k, item) in items.iter().enumerate() {
        let piece = if k + 1 < items.len() {
            format!("{item},")
        } else {
            item.clone()
        };
        if k > 0 {
            if column + 1 + piece.len() > width {
                out.push('\n');
                out.push_str(&" ".repeat(indent));
                column = indent;
            } else {
                out.push(' ');
                column += 1;
            }
        }
        out.push_str(&piece);
        column += piece.len();
    }
    out
}

/// A human-readable report of the build.
pub fn report() -> String {
    let variants: Vec<_> = Variant::all().iter().map(|v| v.name()).collect();
    let variants = wrap_list(&variants, 17, 100);
    format!(
        "lbrmt {VERSION}\n\
         target:          {} ({})\n\
         vector features: {}\n\
         cores:           {}\n\
         kernel variants: {}\n",
        std::env::consts::ARCH,
        std::env::consts::OS,
        vector_features().join(" "),
        cores(),
        variants,
    )
}
