controller_link: {cut_at: 3}
