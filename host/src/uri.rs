//! `file://` URIs of local directories (RFC 8089), for `fmuResourceLocation`.

use std::path::Path;

/// `file:///abs/path` with every byte outside the unreserved set and `/` percent-encoded.
pub fn path_to_file_uri(path: &Path) -> String {
    use std::os::unix::ffi::OsStrExt;
    let mut uri = String::from("file://");
    for &byte in path.as_os_str().as_bytes() {
        if byte.is_ascii_alphanumeric() || b"-._~/".contains(&byte) {
            uri.push(char::from(byte));
        } else {
            uri.push_str(&format!("%{byte:02X}"));
        }
    }
    uri
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spaces_and_non_ascii_are_encoded() {
        assert_eq!(
            path_to_file_uri(Path::new("/tmp/my fmu/rés")),
            "file:///tmp/my%20fmu/r%C3%A9s"
        );
    }
}
