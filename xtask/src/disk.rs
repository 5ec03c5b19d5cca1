//! Free disk space, read with `df`: the suite writes several GB (target/, the venv), and a
//! full disk fails a step with a message (`No space left on device`) that names neither how
//! much was free nor what had used it. Each step's report shows the space free when it began.

use std::path::Path;
use std::process::Command;

/// Bytes available to an unprivileged writer on the file system holding `path`, or `None`
/// when `df` is missing or prints something unexpected (the figure is informative only).
pub fn free_bytes(path: &Path) -> Option<u64> {
    let out = Command::new("df").arg("-Pk").arg(path).output().ok()?;
    if !out.status.success() {
        return None;
    }
    parse_df_available_kib(&String::from_utf8_lossy(&out.stdout)).map(|kib| kib * 1024)
}

/// The "Available" column (KiB) of `df -Pk`'s one data line. POSIX fixes the layout:
/// a header, then `filesystem blocks used available capacity mount`.
fn parse_df_available_kib(text: &str) -> Option<u64> {
    text.lines().nth(1)?.split_whitespace().nth(3)?.parse().ok()
}

/// `12.3 GB`, or `n/a`.
pub fn show(bytes: Option<u64>) -> String {
    bytes.map_or_else(|| "n/a".into(), |b| format!("{:.1} GB", b as f64 / 1e9))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_available_column_of_posix_df() {
        let text = "Filesystem     1024-blocks     Used Available Capacity Mounted on\n\
                    /dev/vda         263174212 70123456  26000000      73% /\n";
        assert_eq!(parse_df_available_kib(text), Some(26_000_000));
        assert_eq!(parse_df_available_kib("Filesystem\n"), None);
        assert_eq!(
            parse_df_available_kib("header\n/dev/x 1 2 three 4% /\n"),
            None
        );
    }

    #[test]
    fn the_working_directory_has_a_free_figure() {
        assert!(free_bytes(Path::new(".")).is_some());
    }
}
