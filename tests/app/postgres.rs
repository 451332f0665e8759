//! A fresh PostgreSQL database per test on the server `.ci/run` starts.

/// `WELDPATH_TEST_POSTGRES_URL`, or a panic: these tests never skip silently.
pub fn admin_url() -> String {
    std::env::var("WELDPATH_TEST_POSTGRES_URL")
        .expect("WELDPATH_TEST_POSTGRES_URL names a PostgreSQL server (.ci/run starts one)")
}

/// Creates an empty database and returns its URL.
pub async fn fresh_database() -> String {
    let admin = admin_url();
    let name = format!("weldpath_it_{}", uuid::Uuid::new_v4().simple());
    let pool = sqlx::PgPool::connect(&admin).await.expect("the test server answers");
    sqlx::query(sqlx::AssertSqlSafe(format!("CREATE DATABASE {name}"))).execute(&pool).await.expect("created");
    pool.close().await;
    let base = admin.rsplit_once('/').map_or(admin.as_str(), |(base, _)| base);
    format!("{base}/{name}")
}
