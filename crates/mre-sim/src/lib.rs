//! # mre-sim: records, closed-loop runs, campaigns, identification, training, reports
