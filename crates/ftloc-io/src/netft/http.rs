//! The HTTP GET that reads a Net F/T's `netftapi2.xml`, with `ureq`
//! (plain HTTP: the sensor's web server has no TLS).

use std::io::Read;
use std::time::Duration;

use super::error::NetFtError;

/// Largest response accepted (bytes); netftapi2.xml is a few kB.
const MAX_RESPONSE_BYTES: u64 = 1 << 20;

/// `GET path` from `host:port` with a connect/read timeout; returns the body
/// of a 200 response.
///
/// # Errors
/// [`NetFtError::Http`] on a connection failure, a timeout, a non-200 status,
/// a malformed response or a body that is not UTF-8.
pub fn get(host: &str, port: u16, path: &str, timeout: Duration) -> Result<String, NetFtError> {
    let fail = |problem: String| NetFtError::Http {
        host: host.to_string(),
        port,
        path: path.to_string(),
        problem,
    };
    let agent: ureq::Agent = ureq::Agent::config_builder()
        .timeout_global(Some(timeout))
        .http_status_as_error(false)
        .max_redirects(0)
        .build()
        .into();
    let url = format!("http://{host}:{port}{path}");
    let mut response = agent.get(&url).call().map_err(|e| fail(e.to_string()))?;
    let status = response.status();
    if status != ureq::http::StatusCode::OK {
        return Err(fail(format!("the server answered `{status}`")));
    }
    let mut raw = Vec::new();
    response
        .body_mut()
        .as_reader()
        .take(MAX_RESPONSE_BYTES)
        .read_to_end(&mut raw)
        .map_err(|e| fail(format!("receive: {e}")))?;
    String::from_utf8(raw).map_err(|_| fail("the body is not UTF-8".into()))
}
