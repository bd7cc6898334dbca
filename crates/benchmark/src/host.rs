//! The machine a benchmark ran on and when it started, as OMPL's log header names them:
//! the host name and CPU from /proc (with fallbacks off Linux), the date in UTC.

/// The machine a benchmark ran on, as OMPL's log header names it.
#[derive(Debug, Clone)]
pub(crate) struct Host {
    /// The host name.
    pub name: String,
    /// When the benchmark started (UTC), `YYYY-MM-DD HH:MM:SS`.
    pub started: String,
    /// The CPU: model and core count.
    pub cpu: String,
}

impl Host {
    /// This machine, now.
    pub(crate) fn here() -> Self {
        let read = |f: &str| std::fs::read_to_string(f).ok();
        let name = read("/proc/sys/kernel/hostname")
            .or_else(|| read("/etc/hostname"))
            .map(|h| h.trim().to_string())
            .filter(|h| !h.is_empty() && !h.contains(char::is_whitespace))
            .unwrap_or_else(|| "localhost".to_string());
        let info = read("/proc/cpuinfo").unwrap_or_default();
        let model = info
            .lines()
            .find(|l| l.starts_with("model name"))
            .and_then(|l| l.split_once(':'))
            .map_or("unknown CPU", |(_, m)| m.trim())
            .to_string();
        let cores = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
        Self {
            name,
            started: utc_now(),
            cpu: format!("{model}; {cores} cores available"),
        }
    }
}

/// The current time, UTC, as [`utc`] writes it.
fn utc_now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    utc(secs)
}

/// `secs` seconds after the Unix epoch, UTC, as `YYYY-MM-DD HH:MM:SS` (the proleptic
/// Gregorian calendar: Howard Hinnant's days-to-civil), as OMPL's log header writes
/// the start. No date crate is in this workspace's registry, hence the hand-written one.
pub fn utc(secs: u64) -> String {
    // u64 seconds span about 2^48 days: well inside i64 arithmetic below.
    let (days, rest) = ((secs / 86_400) as i64, secs % 86_400);
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02} {:02}:{:02}:{:02}",
        rest / 3600,
        rest / 60 % 60,
        rest % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_dates() {
        // Values from Python's datetime.fromtimestamp(secs, timezone.utc).
        for (secs, date) in [
            (0, "1970-01-01 00:00:00"),
            (951_782_400, "2000-02-29 00:00:00"),
            (951_868_799, "2000-02-29 23:59:59"),
            (1_000_000_000, "2001-09-09 01:46:40"),
            (1_709_210_096, "2024-02-29 12:34:56"),
            (4_102_444_799, "2099-12-31 23:59:59"),
            (253_402_300_799, "9999-12-31 23:59:59"),
        ] {
            assert_eq!(utc(secs), date, "{secs}");
        }
    }

    /// The date of day `days` after 1970-01-01, counted a year and a month at a time.
    fn walked(mut days: u64) -> (u64, u64, u64) {
        let leap =
            |y: u64| (y.is_multiple_of(4) && !y.is_multiple_of(100)) || y.is_multiple_of(400);
        let mut year = 1970;
        while days >= if leap(year) { 366 } else { 365 } {
            days -= if leap(year) { 366 } else { 365 };
            year += 1;
        }
        let feb = if leap(year) { 29 } else { 28 };
        let lengths = [31, feb, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
        let mut month = 0;
        while days >= lengths[month] {
            days -= lengths[month];
            month += 1;
        }
        (year, month as u64 + 1, days + 1)
    }

    proptest::proptest! {
        #[test]
        fn agrees_with_counting_the_days(secs in 0u64..253_402_300_800) {
            let (y, m, d) = walked(secs / 86_400);
            let r = secs % 86_400;
            let expected = format!(
                "{y:04}-{m:02}-{d:02} {:02}:{:02}:{:02}",
                r / 3600,
                r / 60 % 60,
                r % 60
            );
            proptest::prop_assert_eq!(utc(secs), expected);
        }
    }
}
