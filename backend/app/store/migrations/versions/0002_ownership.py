"""Ownership of presets: the hash of each preset's edit token, and the team-library flag.

Presets saved before this revision have no edit token: they keep a NULL ``edit_token_hash``
(no owner, so nobody can rename, version or delete them through the API) and are published,
because until now every preset was listed to everyone: publishing them shows nobody anything
new, while leaving them unpublished would hide them from every library for good (no browser
holds a token for them). docs/security/ownership.md says how an operator changes either.

Revision ID: 0002_ownership
Revises: 0001_presets
Create Date: 2026-12-24
"""

import sqlalchemy as sa
from alembic import op

revision = "0002_ownership"
down_revision = "0001_presets"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("presets") as batch:
        batch.add_column(sa.Column("edit_token_hash", sa.String(64), nullable=True))
        batch.add_column(
            sa.Column("published", sa.Boolean(), nullable=False, server_default=sa.false())
        )
    presets = sa.table("presets", sa.column("published", sa.Boolean()))
    op.execute(sa.update(presets).values(published=True))
    op.create_index("ix_presets_published", "presets", ["published"])


def downgrade() -> None:
    op.drop_index("ix_presets_published", table_name="presets")
    with op.batch_alter_table("presets") as batch:
        batch.drop_column("published")
        batch.drop_column("edit_token_hash")
